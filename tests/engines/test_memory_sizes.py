"""Both episode memories give byte-identical Decision cycles as a run grows (issue 20).

One seeded synthetic run (``tests/factories/synthetic.py``: macro-actions, readings, pain and tutor
Rewards, some logged late, a State every simulated second) grows through the real projectors — the
in-process memory, and the batched graph projector into Neo4j — to several sizes. At each size
Decision Engines with several settings run a cycle on each memory: the events they return must
encode to the same bytes, and the Neo4j memory must read a cycle in its few statements.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext
from mhbp.engines.decision import DecisionEngine
from mhbp.engines.memory import InProcessMemory
from mhbp.engines.memory.neo4j import Neo4jMemory
from mhbp.graphdb.read import GraphReader
from mhbp.ids import IdCounter
from projections.base import NODE_KINDS
from projections.graph import GraphProjector
from recorders.events import DecisionMade, RunStarted, encode
from tests.factories import decision_graph as g
from tests.factories import synthetic

SIZES = (2_000, 8_000, 24_000)
"""Nodes (Actions, Perceptions, States, Rewards) the run grows to."""
NODE_EVENTS = frozenset(NODE_KINDS) - {RunStarted.KIND}
CYCLE_STATEMENTS = {"decision_cycle_readings", "decision_cycle_chains", "decision_plan_nodes"}


def settings(rel: str) -> list[RunConfig]:
    """The default decision settings and a few that change what a cycle reads."""
    base = RunConfig()
    base = dataclasses.replace(base, graph=dataclasses.replace(base.graph, sequence_rel=rel))
    variants = [{}, {"max_hops": 3, "cost_per_step": 0.5}, {"max_similar_states": 4, "max_paths": 7},
                {"cluster_window_seconds": 0.0, "max_perception_name_count": 2}, {"similarity_threshold": 0.1}]
    return [dataclasses.replace(base, decision=dataclasses.replace(base.decision, **v)) for v in variants]


@pytest.mark.slow
@pytest.mark.parametrize(("rel", "sizes"), [("SEQUENCE", SIZES), ("SpecificSEQUENCE", SIZES[:1])])
def test_both_memories_decide_alike_as_the_run_grows(rel, sizes, neo4j_driver, neo4j_settings, run_id) -> None:
    db = neo4j_settings.database
    g.ensure_schema(neo4j_driver, db)
    window = RunConfig().decision.state_perceptions
    inproc = InProcessMemory(window=window)
    projector = GraphProjector(neo4j_driver, db)
    neo = Neo4jMemory(GraphReader(neo4j_driver, db, run_id), sync=projector.flush, window=window)
    stream = synthetic.events(run_id, 10**9, seed=5, disorder=0.05, ended=False, sequence_rel=rel)
    index = nodes = max_id = last_t = 0
    decided = with_paths = 0
    try:
        for size in sizes:
            while nodes < size:
                event = next(stream)
                for memory in (inproc, projector, neo):
                    memory.process_event(index, event)
                index += 1
                nodes += event.KIND in NODE_EVENTS
                last_t = max(last_t, event.t_ns)
                max_id = max([max_id] + [v for k in ("action_id", "perception_id", "state_id", "reward_id")
                                         if isinstance(v := getattr(event, k, None), int)])
            neo.sync()
            for config in settings(rel):
                now = last_t + 1_000_000_000
                results = []
                for memory in (inproc, neo):
                    engine = DecisionEngine(EngineContext(config=config, rng=np.random.default_rng(0), body=None,  # type: ignore[arg-type]
                                                          ids=IdCounter(max_id + 1), memory=memory))
                    before = neo.statements.copy()
                    results.append(engine.cycle(now, 1, ()))
                    asked = neo.statements - before
                    assert set(asked) <= CYCLE_STATEMENTS, asked
                mine, theirs = results
                assert [encode(e) for e in mine.events] == [encode(e) for e in theirs.events], (size, config.decision)
                assert mine.plan == theirs.plan
                made = next(e for e in mine.events if isinstance(e, DecisionMade))
                with_paths += bool(made.candidates)
                decided += made.outcome == "decide"
        assert with_paths >= len(sizes) and decided >= 1, "the cycles should find paths and follow some"
    finally:
        g.delete(neo4j_driver, db, run_id)
