"""The episode memory's contract without a database: the engines see typed records, never row
shapes or JSON strings; only the Neo4j memory imports the graph layer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext
from mhbp.engines.decision import DecisionEngine
from mhbp.engines.memory import Action, InProcessMemory, NextState, Path, Reading, Reward, State
from mhbp.ids import IdCounter
from recorders.events import DecisionMade, MacroActionCreated
from tests.factories import decision_graph as g
from tests.test_architecture import ROOT, import_graph

NEO4J_MEMORY = "mhbp.engines.memory.neo4j"


def test_only_the_neo4j_memory_imports_the_graph_layer() -> None:
    graph = import_graph()
    offenders = sorted(
        f"{module} imports {', '.join(sorted(m for m in imported if m.startswith('mhbp.graphdb')))}"
        for module, imported in graph.items()
        if module.startswith("mhbp.engines") and module != NEO4J_MEMORY and any(m.startswith("mhbp.graphdb") for m in imported)
    )
    assert not offenders, offenders
    assert any(m.startswith("mhbp.graphdb") for m in graph[NEO4J_MEMORY]), "the check sees the backend's import"
    assert (ROOT / "mhbp/engines/memory/neo4j.py").is_file()


def test_an_engine_context_has_no_graph() -> None:
    assert "graph" not in {f.name for f in dataclasses.fields(EngineContext)}, "engines read only ctx.memory"


def two_rewards() -> tuple[g.Episode, dict[str, int]]:
    """S1 -a1-> R1 (+5) -> S2, then the same readings again: a cycle that decides to replay a1."""
    ep = g.Episode()
    ids: dict[str, int] = {}
    ep.perceive(1.0, "A", 0.5)
    ids["s1"] = ep.state(1.5)
    ids["a1"] = ep.action(2.0, position=0.25)
    ids["r1"] = ep.reward(3.0, 5.0, action=ids["a1"])
    ep.perceive(3.5, "A", 0.9)
    ids["s2"] = ep.state(4.0, action_ids=(ids["a1"],))
    ep.perceive(10.0, "A", 0.5)
    return ep, ids


def fed(config: RunConfig, episode: g.Episode) -> InProcessMemory:
    memory = InProcessMemory(window=config.decision.state_perceptions)
    for index, event in enumerate(g.stream("contract", config, episode)):
        memory.process_event(index, event)
    return memory


def test_the_in_process_memory_holds_the_events_own_calls(monkeypatch) -> None:
    """No JSON on the in-process path: the memory keeps each macro-action's MicroCall tuple, and a
    cycle that replays it copies those very calls (the JSON encoder and parser are made to fail)."""
    import mhbp.actions.macro as macro
    import projections.rows as rows

    def refuse(*args, **kwargs):
        raise AssertionError("a JSON round trip on the in-process path")

    monkeypatch.setattr(rows, "calls_json", refuse)
    monkeypatch.setattr(macro, "parse_calls_json", refuse)
    config = RunConfig()
    episode, ids = two_rewards()
    memory = fed(config, episode)
    made = next(e for e in episode.events if isinstance(e, MacroActionCreated))
    action = memory.plan_nodes([], [ids["a1"]]).actions[ids["a1"]]
    assert isinstance(action, Action) and action.calls is made.calls
    assert memory.action_at(0) is action, "the same record, not a copy"

    engine = DecisionEngine(EngineContext(config=config, rng=np.random.default_rng(0), body=None,  # type: ignore[arg-type]
                                          ids=IdCounter(episode.ids.peek), memory=memory))
    result = engine.cycle(g.ns(11.0), 1, ())
    decision = next(e for e in result.events if isinstance(e, DecisionMade))
    assert decision.outcome == "decide" and decision.similar_states == (ids["s1"],)
    (copy,) = [e for e in result.events if isinstance(e, MacroActionCreated)]
    assert copy.parents == (ids["a1"],) and copy.calls is made.calls
    assert result.plan[0].expected == {"A": 0.9}


def test_every_answer_is_a_typed_record() -> None:
    config = RunConfig()
    episode, ids = two_rewards()
    memory = fed(config, episode)
    assert all(isinstance(r, Reading) for r in memory.current_perceptions(3))
    (path,) = memory.paths([ids["s1"]], "SEQUENCE>", 3, 0.0, 10)
    assert isinstance(path, Path) and path.node_ids == (ids["s1"], ids["r1"])
    assert path.next_state == NextState(ids["s2"], (ids["a1"],), (g.ns(2.0),)), "with its actions' creation times"
    chain = memory.chain_after(0, 0, 10)
    assert [type(n) for n in chain] == [State, Reward, State]
    assert chain[1] == Reward(id=ids["r1"], t_ns=g.ns(3.0), value=5.0, source="tutor", action_id=ids["a1"])
    nodes = memory.plan_nodes([ids["s2"], ids["r1"], ids["s2"]], [ids["a1"], 999])
    assert nodes.states == {ids["s2"]: chain[2]} and list(nodes.actions) == [ids["a1"]], "each once; a Reward is no State"
    assert memory.states_after([(0, 0), (g.ns(3.0), ids["r1"]), (g.ns(99.0), 0)]) == [ids["s1"], ids["s2"], None]
    with pytest.raises(AttributeError):
        chain[0].id = 5  # type: ignore[misc]  # frozen: a record is shared, never changed
