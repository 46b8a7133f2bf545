"""Property test: both episode-memory backends give every query's answer, in the same order.

Seeded random event streams (readings on a coarse value grid with shared times, so thresholds,
ties and the ``(t_ns, id)`` order all matter; late Rewards and States, so the chain's insert path
runs) go through the real graph projector (small batches, so flushes fall anywhere) into Neo4j
and through the in-process projector. At several points of each stream every query is asked
with random arguments of both memories and the answers must be equal, row for row; the Neo4j
memory's one-statement cycle read must also equal the same reads composed from single queries.
"""

from __future__ import annotations

import dataclasses
import functools

import msgspec
import numpy as np
import pytest

from mhbp.config.model import RunConfig
from mhbp.engines import similarity
from mhbp.engines.memory import DecisionRequest, NextState, Path
from mhbp.engines.memory.inproc import InProcessMemory
from mhbp.engines.memory.neo4j import Neo4jMemory
from mhbp.graphdb.read import GraphReader
from projections.graph import GraphProjector
from recorders.events import (
    Event,
    FeedbackGiven,
    MacroActionCreated,
    MicroCall,
    PerceptionRecorded,
    RunStarted,
    StateCreated,
)
from tests.factories import decision_graph as g
from tests.factories.queries import TEST_QUERIES

NAMES = ("A", "B", "C", "D", "E")
WINDOW = 12


def random_stream(run_id: str, rng: np.random.Generator, n: int, rel: str) -> list[Event]:
    """A header and ``n`` events of the kinds the memory holds, with deliberate ties and disorder."""
    config = RunConfig()
    config = dataclasses.replace(config, graph=dataclasses.replace(config.graph, sequence_rel=rel))
    out: list[Event] = [RunStarted(t_ns=0, run_id=run_id, experiment="prop", seed=0, config=config.to_dict(),
                                   body_name="none", body_sha256="0" * 64, versions={})]
    next_id, t = 1, 0
    actions: list[int] = []
    recent: list[tuple[int, str, float]] = []
    since_state: list[int] = []
    for _ in range(n):
        t += int(rng.choice([0, 0, 100_000_000, 250_000_000, 1_000_000_000]))  # equal times happen often
        nid, next_id = next_id, next_id + 1
        kind = rng.random()
        if kind < 0.15:
            direction = str(rng.choice(["in", "out", "mixed"]))
            call = MicroCall("function_0002", {"name": str(rng.choice(NAMES)), "position": float(rng.integers(-3, 4)) / 2,
                                               "multiplier": 1.0})
            out.append(MacroActionCreated(t_ns=t, action_id=nid, engine="babbling", calls=(call,) * int(rng.integers(1, 3)),
                                          cost=float(rng.choice([0.0, 0.5])), direction=direction))
            actions.append(nid)
            since_state.append(nid)
        elif kind < 0.6:
            name = str(rng.choice(NAMES))
            value = float(rng.integers(-4, 5)) / 4  # a coarse grid: many equal and near values
            action = int(rng.choice(actions)) if actions and rng.random() < 0.7 else None
            out.append(PerceptionRecorded(t_ns=t, perception_id=nid, name=name, value=value, action_id=action))
            recent = ([(nid, name, value)] + recent)[:WINDOW]
        elif kind < 0.8:
            late = t - int(rng.integers(1, 3)) * 250_000_000 if rng.random() < 0.15 else t
            value = float(rng.choice([-3.0, -0.5, 0.5, 1.0, 10.0]))
            action = int(rng.choice(actions)) if actions and rng.random() < 0.6 else None
            out.append(FeedbackGiven(t_ns=max(late, 0), reward_id=nid, value=value, source=str(rng.choice(["tutor", "task", "pain"])), action_id=action))
        else:
            late = t - 250_000_000 if rng.random() < 0.05 else t
            values: dict[str, float] = {}
            for _, name, value in recent:
                values.setdefault(name, value)
            out.append(StateCreated(t_ns=max(late, 0), state_id=nid, perception_ids=tuple(p for p, _, _ in recent),
                                    values=dict(sorted(values.items())), action_ids=tuple(since_state)))
            since_state = []
    return out


def typed(value) -> bool:
    """Records, numbers, strings and None, in tuples, lists or id-keyed maps: no row dicts, no JSON text."""
    if isinstance(value, msgspec.Struct):
        return all(typed(getattr(value, f)) for f in value.__struct_fields__ if f != "calls") and (
            not hasattr(value, "calls") or all(isinstance(c, MicroCall) for c in value.calls))
    if isinstance(value, (list, tuple)):
        return all(typed(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, int) and typed(v) for k, v in value.items())
    if isinstance(value, str):
        return not value.startswith(("[", "{"))
    return value is None or isinstance(value, (int, float))


def apoc_paths(driver, database: str, run_id: str, starts: list[int], rel_filter: str, max_hops: int,
               cost_per_step: float, max_paths: int) -> list[Path]:
    """The paths APOC expands along the graph's own chain relationships (``tests/cypher/``): the
    reference both memories' walk of the chain as a list must equal."""
    rows, _, _ = driver.execute_query(
        TEST_QUERIES.load("decision_paths_apoc"),
        {"run": run_id, "starts": [{"id": s, "rank": r} for r, s in enumerate(starts)], "rel_filter": rel_filter,
         "max_hops": max_hops, "cost_per_step": cost_per_step, "max_paths": max_paths},
        database_=database,
    )
    def next_state(r) -> NextState | None:
        if r["next_state"] is None:
            return None
        created = {a: t for a, t in r["next_action_times"] if a is not None}
        return NextState(r["next_state"], tuple(r["next_actions"]), tuple(created.get(a) for a in r["next_actions"]))

    return [Path(start=r["start"], rank=r["rank"], steps=r["steps"], value=r["value"], rewards=tuple(r["rewards"]),
                 node_ids=tuple(r["node_ids"]), action_lists=tuple(tuple(a) for a in r["action_lists"]),
                 end_t=r["end_t"], end_action=r["end_action"], next_state=next_state(r))
            for r in rows]


def ask_both(a, b, rng: np.random.Generator, events: list[Event], rel: str, reference) -> int:
    """Ask both memories every query with random arguments; returns how many non-empty answers matched."""
    readings = [e for e in events if isinstance(e, PerceptionRecorded)]
    states = [e.state_id for e in events if isinstance(e, StateCreated)]
    node_keys = [(e.t_ns, getattr(e, "state_id", None) or getattr(e, "reward_id", None) or getattr(e, "perception_id", 0))
                 for e in events[1:]]
    ids = [k[1] for k in node_keys]
    hits = 0

    def same(x, y) -> None:
        nonlocal hits
        assert x == y
        assert typed(x) and typed(y), f"an answer that is not a typed record: {x!r:.200}"
        hits += bool(x)

    for limit in (1, 5, WINDOW):
        same(a.current_perceptions(limit), b.current_perceptions(limit))
        same(a.current_perceptions(limit), b.current_perceptions_from_graph(limit))
    same(a.perception_names(), b.perception_names())
    for direction in (None, "in", "out", "mixed"):
        count = a.action_count(direction)
        same(count, b.action_count(direction))
        for offset in (0, count // 2, count - 1, count):
            same(a.action_at(offset, direction), b.action_at(offset, direction))
    for _ in range(4):
        if not readings:
            break
        picked = [readings[int(i)] for i in rng.integers(len(readings), size=int(rng.integers(1, 4)))]
        values = {e.name: e.value + float(rng.choice([0.0, 0.1, -0.25])) for e in picked}
        threshold = float(rng.choice([0.0, 0.1, 0.25, 0.5]))
        current = similarity.search_ranges(values, threshold)
        exclude = tuple(e.perception_id for e in picked)
        for limit in (3, 40, 10_000):
            same(a.similar_readings(current, threshold, exclude, limit), b.similar_readings(current, threshold, exclude, limit))
        points = [(int(t), int(n)) for t, n in
                  [node_keys[int(j)] for j in rng.integers(len(node_keys), size=6)] + [(int(rng.integers(0, 10**10)), 0)]]
        same(a.states_after(points), b.states_after(points))
        request = DecisionRequest(
            current=current, threshold=threshold, exclude=exclude, limit=int(rng.choice([5, 50, 500])),
            window_ns=int(rng.choice([0, 500_000_000, 2_000_000_000])), min_names=int(rng.integers(0, 3)),
            max_similar=int(rng.integers(1, 6)), state_id=int(rng.choice(states)) if states else -1,
            rel_filter=f"{rel}>", max_hops=int(rng.integers(1, 8)), cost_per_step=float(rng.choice([0.0, 0.5])),
            max_paths=int(rng.choice([2, 200])),
        )
        before = b.statements.copy()
        one = b.decision_inputs(request)
        asked = b.statements - before
        assert set(asked) <= {"decision_cycle_readings", "decision_cycle_chains"}, asked
        assert asked["decision_cycle_readings"] == 1
        if asked["decision_cycle_chains"] > 1:  # another chunk of clusters only while too few States were found
            assert len(one.similar) < request.max_similar, asked
        same(a.decision_inputs(request), one)
        same(one, b.decision_inputs_composed(request))
    if states:
        starts = list(dict.fromkeys(int(states[int(j)]) for j in rng.integers(len(states), size=5)))
        starts.append(ids[0])  # maybe not a State: no paths from it
        for hops, cost, most in ((1, 0.0, 200), (4, 0.5, 200), (9, 0.0, 3)):
            rows = a.paths(starts, f"{rel}>", hops, cost, most)
            same(rows, b.paths(starts, f"{rel}>", hops, cost, most))
            same(rows, reference(starts, f"{rel}>", hops, cost, most))
        same(a.paths(starts, "OTHER>", 4, 0.0, 200), [])
        some = [int(i) for i in rng.choice(ids, size=min(8, len(ids)), replace=False)]
        for state_ids, action_ids in ((some + states[:3], some), ([], some[:2] + some[:2])):
            mine, theirs = a.plan_nodes(state_ids, action_ids), b.plan_nodes(state_ids, action_ids)
            assert mine == theirs and typed(mine) and typed(theirs)
            same(mine.states, theirs.states)
            same(mine.actions, theirs.actions)
    for t, n in [node_keys[int(j)] for j in rng.integers(len(node_keys), size=4)] + [(0, 0), (10**12, 0)]:
        for limit in (0, 1, 7, 10_000):  # the transitions since a point (the graph engine's read)
            same(a.chain_after(t, n, limit), b.chain_after(t, n, limit))
    return hits


@pytest.mark.parametrize("seed", range(6))
def test_both_memories_answer_every_query_alike(seed, neo4j_driver, neo4j_settings, run_id) -> None:
    rng = np.random.default_rng(seed)
    rel = ("SEQUENCE", "SpecificSEQUENCE")[seed % 2]
    events = random_stream(run_id, rng, int(rng.integers(150, 400)), rel)
    db = neo4j_settings.database
    g.ensure_schema(neo4j_driver, db)
    projector = GraphProjector(neo4j_driver, db, batch_size=int(rng.integers(3, 40)))
    inproc = InProcessMemory(window=WINDOW)
    neo = Neo4jMemory(GraphReader(neo4j_driver, db, run_id), sync=projector.flush, window=WINDOW)
    cuts = sorted({int(c) for c in rng.integers(2, len(events), size=3)} | {len(events)})
    try:
        done, hits = 0, 0
        for cut in cuts:
            for index in range(done, cut):  # live = offline: both are asked after the same prefix
                for memory in (inproc, neo, projector):
                    memory.process_event(index, events[index])
            done = cut
            neo.sync()
            hits += ask_both(inproc, neo, rng, events[:cut], rel, functools.partial(apoc_paths, neo4j_driver, db, run_id))
        assert hits > 20, "the random queries found too little to compare"
    finally:
        g.delete(neo4j_driver, db, run_id)
