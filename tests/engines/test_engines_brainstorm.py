"""Brainstorm Engine: figs. 33-34 logic, and picking two macro-actions from a real Neo4j graph."""

from __future__ import annotations

import numpy as np
import pytest

from mhbp.body import Controller, load_body
from mhbp.config.model import RunConfig
from mhbp.seeding import named_stream
from mhbp.engines.base import EngineContext, create_engine
from mhbp.registry import ENGINES
from mhbp.engines.brainstorm import BrainstormEngine, combine, nudge
from mhbp.errors import RegistryError
from mhbp.engines.memory.neo4j import Neo4jMemory
from mhbp.graphdb.read import GraphReader
from mhbp.ids import IdCounter
from projections.graph import GraphProjector
from recorders.events import MacroActionCreated, MicroCall, RunStarted


def graph_memory(driver, database: str, run_id: str) -> Neo4jMemory:
    """The ``neo4j`` episode memory over a graph written beforehand (nothing to sync)."""
    return Neo4jMemory(GraphReader(driver, database, run_id), sync=lambda: None)


def _move(motor: str, position: float) -> MicroCall:
    return MicroCall("function_0002", {"motor": motor, "position": position, "multiplier": 1.0})


def test_combine_keeps_half_of_the_first_and_at_most_one_of_the_second() -> None:
    a = [_move("RArmShx", float(i)) for i in range(6)]
    b = [_move("LArmShx", float(i)) for i in range(6)]
    rng = np.random.default_rng(11)
    kept_a = kept_b = 0
    for _ in range(300):
        out = combine(a, b, rng)
        from_b = [c for c in out if c.params["motor"] == "LArmShx"]
        from_a = [c for c in out if c.params["motor"] == "RArmShx"]
        assert len(from_b) <= 1, "fig. 33 breaks after the first element of the second action"
        assert from_a == [c for c in a if c in from_a], "elements of the first keep their order"
        assert out[: len(from_a)] == from_a
        kept_a += len(from_a)
        kept_b += len(from_b)
    assert 0.4 < kept_a / (300 * 6) < 0.6
    assert 0.85 < kept_b / 300 <= 1.0  # 1 - 2**-6


def test_nudge_moves_numbers_by_plus_or_minus_half_only() -> None:
    rng = np.random.default_rng(2)
    call = MicroCall("function_0002", {"motor": "RArmShx", "position": 0.25, "multiplier": 1.0})
    steps = set()
    for _ in range(50):
        out = nudge(call, rng, 0.5)
        assert out.params["motor"] == "RArmShx"
        steps.add(round(out.params["position"] - 0.25, 9))
        steps.add(round(out.params["multiplier"] - 1.0, 9))
    assert steps == {-0.5, 0.5}
    spec = MicroCall("function_0002", {"motor": "M", "position": {"random": "uniform", "low": 0, "high": 1}})
    assert nudge(spec, rng, 0.5) == spec, "random specs and strings are left alone"


def test_registry_and_streams() -> None:
    ctx = EngineContext(config=RunConfig(), rng=named_stream(1, "brainstorm"), body=None, ids=IdCounter())
    assert isinstance(create_engine("brainstorm", ctx), BrainstormEngine)
    assert {"babbling", "brainstorm", "understanding", "decision"} <= set(ENGINES.names())
    with pytest.raises(RegistryError, match="did you mean 'brainstorm'"):
        create_engine("brainstrom", ctx)
    same = [named_stream(9, "babbling").random() for _ in range(2)]
    assert same[0] == same[1]
    assert named_stream(9, "babbling").random() != named_stream(9, "brainstorm").random()
    assert named_stream(9, "babbling").random() != named_stream(10, "babbling").random()


@pytest.fixture()
def graph_with_actions(neo4j_driver, neo4j_settings, run_id):
    projector = GraphProjector(neo4j_driver, database=neo4j_settings.database)
    header = RunStarted(t_ns=0, run_id=run_id, experiment="test", seed=1, config=RunConfig().to_dict(),
                        body_name="atlas", body_sha256="0" * 64, versions={})
    projector.process_event(0, header)
    calls_a = (_move("RArmShx", 0.1), _move("RArmShx", 0.2), _move("RArmShx", 0.3))
    calls_b = (MicroCall("function_0007", {"motor": "LArmShx", "delta": 0.1}),)
    projector.process_event(1, MacroActionCreated(t_ns=1, action_id=1, engine="babbling", calls=calls_a))
    projector.process_event(2, MacroActionCreated(t_ns=2, action_id=2, engine="babbling", calls=calls_b))
    projector.flush()
    yield graph_memory(neo4j_driver, neo4j_settings.database, run_id), calls_a, calls_b
    projector.drop(run_id)


def test_brainstorm_combines_two_actions_from_the_graph(graph_with_actions) -> None:
    graph, calls_a, calls_b = graph_with_actions
    controller = Controller(load_body("atlas"), RunConfig())
    ids = IdCounter(start=10)
    engine = BrainstormEngine(EngineContext(config=RunConfig(), rng=named_stream(1, "brainstorm"), memory=graph, body=controller, ids=ids))
    assert engine.memory_size() == 2
    made = [engine.brainstorm(100 + i) for i in range(20)]
    assert all(len(m) == 1 for m in made)
    motors_seen = set()
    for (event,) in made:
        assert event.engine == "brainstorm" and sorted(event.parents) == [1, 2]
        assert 1 <= len(event.calls) <= RunConfig().brainstorm.max_size
        for call in event.calls:
            motors_seen.add(call.params["motor"])
            origin = [c for c in calls_a + calls_b if c.function == call.function and c.params["motor"] == call.params["motor"]]
            key = "position" if call.function == "function_0002" else "delta"
            assert any(abs(abs(call.params[key] - o.params[key]) - 0.5) < 1e-9 for o in origin), "nudged by ±0.5"
        controller.validate(event.calls)
    assert motors_seen == {"RArmShx", "LArmShx"}
    assert [e.action_id for (e,) in made] == list(range(10, 30))
    again = BrainstormEngine(EngineContext(config=RunConfig(), rng=named_stream(1, "brainstorm"), memory=graph, body=controller, ids=IdCounter(start=10)))
    assert [again.brainstorm(100 + i) for i in range(20)] == made, "same seed, same graph: same brainstorms"


def test_brainstorm_needs_two_actions(neo4j_driver, neo4j_settings, run_id) -> None:
    graph = graph_memory(neo4j_driver, neo4j_settings.database, run_id)
    engine = BrainstormEngine(EngineContext(config=RunConfig(), rng=named_stream(1, "brainstorm"), memory=graph, body=None, ids=IdCounter()))
    assert engine.memory_size() == 0
    assert engine.brainstorm(0) == []


def test_brainstorm_out_combines_only_out_actions(neo4j_driver, neo4j_settings, run_id) -> None:
    """In the in/out mode exploring means moving: ``direction="out"`` never picks a perception action."""
    projector = GraphProjector(neo4j_driver, database=neo4j_settings.database)
    header = RunStarted(t_ns=0, run_id=run_id, experiment="test", seed=1, config=RunConfig().to_dict(),
                        body_name="atlas", body_sha256="0" * 64, versions={})
    projector.process_event(0, header)
    perceive = (MicroCall("function_0005", {"motor": "RArmShx"}),)
    actions = [(1, perceive, "in"), (2, (_move("RArmShx", 0.1),), "out"), (3, perceive, "in"),
               (4, (MicroCall("function_0007", {"motor": "LArmShx", "delta": 0.1}),), "out"), (5, perceive, "in")]
    for index, (aid, calls, direction) in enumerate(actions, start=1):
        projector.process_event(index, MacroActionCreated(t_ns=index, action_id=aid, engine="babbling", calls=calls, direction=direction))
    projector.flush()
    try:
        graph = graph_memory(neo4j_driver, neo4j_settings.database, run_id)
        controller = Controller(load_body("atlas"), RunConfig())
        engine = BrainstormEngine(EngineContext(config=RunConfig(), rng=named_stream(3, "brainstorm"), memory=graph,
                                                body=controller, ids=IdCounter(start=10)))
        assert engine.memory_size() == 5 and engine.memory_size("out") == 2 and engine.memory_size("in") == 3
        for i in range(15):
            (event,) = engine.brainstorm(100 + i, direction="out")
            assert sorted(event.parents) == [2, 4]
            assert event.direction == "out" and all(c.function != "function_0005" for c in event.calls)
        parents = {p for i in range(30) for e in engine.brainstorm(200 + i) for p in e.parents}
        assert parents & {1, 3, 5}, "without a direction every action can be picked"
    finally:
        projector.drop(run_id)
