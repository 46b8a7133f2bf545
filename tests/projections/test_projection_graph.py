"""Graph-specific projection tests on the real Neo4j: relationship types per config, chain order,
Parameter nodes, late events, schema, and a server that is not there."""

from __future__ import annotations

import dataclasses
import json

import pytest

from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, Neo4jUnavailableError
from tests.factories import synthetic as _synthetic
from projections.fingerprint import graph_stats
from projections.graph import GraphProjector
from recorders.events import FeedbackGiven, MacroActionCreated, PerceptionRecorded, StateCreated

DB = "neo4j"


@pytest.fixture()
def projector(neo4j_driver, run_id):  # noqa: ANN001, ANN201
    p = GraphProjector(neo4j_driver, DB, batch_size=300)
    yield p
    p.drop(run_id)


def _feed(p: GraphProjector, events: list, flush_every: int | None = None) -> None:
    for i, e in enumerate(events):
        p.process_event(i, e)
        if flush_every and i % flush_every == 0:
            p.flush()
    p.flush()


def _rows(driver, query: str, run_id: str) -> list[dict]:  # noqa: ANN001
    # test-only inspection queries; the project's own statements live in cypher/
    records, _, _ = driver.execute_query(query, {"run": run_id}, database_=DB)
    return [r.data() for r in records]


def _chain_is_forward_and_linear(driver, run_id: str, rel: str, labels: str) -> int:  # noqa: ANN001
    back = _rows(driver, f"MATCH (a {{run: $run}})-[:{rel}]->(b) "
                         "WHERE NOT (a.t_ns < b.t_ns OR (a.t_ns = b.t_ns AND a.id < b.id)) RETURN a.id AS a", run_id)
    assert back == [], f"{rel} points backwards in time"
    degrees = _rows(driver, f"MATCH (n:{labels} {{run: $run}}) "
                            f"RETURN COUNT {{ (n)-[:{rel}]->() }} AS o, COUNT {{ ()-[:{rel}]->(n) }} AS i", run_id)
    assert all(d["o"] <= 1 and d["i"] <= 1 for d in degrees), f"{rel} is not a simple chain"
    heads = [d for d in degrees if d["i"] == 0]
    assert len(heads) == 1, f"{rel} has {len(heads)} heads"
    return sum(d["o"] for d in degrees)


def test_baseline_config_gives_sequence_only(projector, neo4j_driver, run_id) -> None:
    events = list(_synthetic.events(run_id, 1200, seed=2))
    _feed(projector, events)
    _, types = graph_stats(neo4j_driver, DB, run_id)
    chain = sum(isinstance(e, (StateCreated, FeedbackGiven)) for e in events)
    assert types == {"SEQUENCE": chain - 1}
    assert _chain_is_forward_and_linear(neo4j_driver, run_id, "SEQUENCE", "State|Reward") == chain - 1


def test_experiment_6_config_gives_specific_created_and_generic(projector, neo4j_driver, run_id) -> None:
    events = list(_synthetic.events(run_id, 1200, seed=2, sequence_rel="SpecificSEQUENCE", created_rel=True,
                                    generic_sequence=True))
    _feed(projector, events)
    _, types = graph_stats(neo4j_driver, DB, run_id)
    chain = sum(isinstance(e, (StateCreated, FeedbackGiven)) for e in events)
    generic = chain + sum(isinstance(e, MacroActionCreated) for e in events)
    created = sum(isinstance(e, PerceptionRecorded) and e.action_id is not None for e in events)
    assert types == {"SpecificSEQUENCE": chain - 1, "GenericSEQUENCE": generic - 1, "CREATED": created}
    _chain_is_forward_and_linear(neo4j_driver, run_id, "SpecificSEQUENCE", "State|Reward")
    _chain_is_forward_and_linear(neo4j_driver, run_id, "GenericSEQUENCE", "Action|State|Reward")
    wrong = _rows(neo4j_driver, "MATCH (a:Action {run: $run})-[:CREATED]->(p:Perception) "
                                "WHERE p.action_id <> a.id RETURN p.id AS p", run_id)
    assert wrong == []


@pytest.mark.slow
def test_late_events_are_inserted_at_their_place(projector, neo4j_driver, run_id) -> None:
    """Rewards logged after a later State (out of (t_ns, id) order) across flushes still chain in order."""
    events = list(_synthetic.events(run_id, 2500, seed=8, disorder=0.8, generic_sequence=True))
    keys = [(e.t_ns, e.reward_id) for e in events if isinstance(e, FeedbackGiven)]
    assert keys != sorted(keys), "the stream has no late event to insert"
    _feed(projector, events, flush_every=5)
    fp = projector.fingerprint(run_id)
    chain = sum(isinstance(e, (StateCreated, FeedbackGiven)) for e in events)
    assert _chain_is_forward_and_linear(neo4j_driver, run_id, "SEQUENCE", "State|Reward") == chain - 1
    _chain_is_forward_and_linear(neo4j_driver, run_id, "GenericSEQUENCE", "Action|State|Reward")
    projector.drop(run_id)
    _feed(GraphProjector(neo4j_driver, DB, batch_size=100_000), events)  # one batch: sorted, no inserts
    assert projector.fingerprint(run_id) == fp


def test_nodes_carry_the_contract_properties(projector, neo4j_driver, run_id) -> None:
    events = list(_synthetic.events(run_id, 400, seed=6))
    _feed(projector, events)
    run = _rows(neo4j_driver, "MATCH (r:Run {run: $run}) RETURN properties(r) AS p", run_id)[0]["p"]
    assert run["id"] == run_id and run["experiment"] == "synthetic" and run["seed"] == 6
    assert json.loads(run["config"])["graph"]["sequence_rel"] == "SEQUENCE"
    params = {r["name"]: r["value"] for r in _rows(neo4j_driver, "MATCH (p:Parameter {run: $run}) RETURN p.name AS name, p.value AS value", run_id)}
    default = RunConfig()
    assert params == {
        "BabblingDecreaseRate": default.babbling.decrease_rate,
        "PerceptionFocus": list(default.perception.focus),
        "BrainstormingPausing": default.brainstorm.pausing,
        "MacroActionMaxSize": default.brainstorm.max_size,
        "DecisionEngineStateNodes": default.decision.state_perceptions,
    }
    state_event = next(e for e in events if isinstance(e, StateCreated))
    state = _rows(neo4j_driver, f"MATCH (s:State {{run: $run, id: {state_event.state_id}}}) RETURN properties(s) AS p", run_id)[0]["p"]
    assert dict(zip(state["names"], state["values"], strict=True)) == state_event.values
    assert state["names"] == sorted(state_event.values)
    assert state["perception_ids"] == list(state_event.perception_ids)
    action_event = next(e for e in events if isinstance(e, MacroActionCreated))
    action = _rows(neo4j_driver, f"MATCH (a:Action {{run: $run, id: {action_event.action_id}}}) RETURN properties(a) AS p", run_id)[0]["p"]
    assert [c["function"] for c in json.loads(action["calls"])] == [c.function for c in action_event.calls]
    assert action["engine"] == action_event.engine and action["source"]


def test_two_runs_live_side_by_side(projector, neo4j_driver, run_id) -> None:
    other = run_id + "-b"
    try:
        _feed(projector, list(_synthetic.events(run_id, 500, seed=1)))
        alone = projector.fingerprint(run_id)
        _feed(GraphProjector(neo4j_driver, DB), list(_synthetic.events(other, 500, seed=1)))
        assert projector.fingerprint(run_id) == alone
        assert projector.fingerprint(other) == alone  # the run id is not part of the fingerprint
        assert graph_stats(neo4j_driver, DB, run_id) == graph_stats(neo4j_driver, DB, other)
    finally:
        projector.drop(other)


def test_schema_has_keys_and_decision_indexes(projector, neo4j_driver) -> None:
    cons = _rows(neo4j_driver, "SHOW CONSTRAINTS YIELD labelsOrTypes, properties, type RETURN *", "")
    keyed = {c["labelsOrTypes"][0] for c in cons if c["properties"] == ["run", "id"] and c["type"] == "UNIQUENESS"}
    assert {"Run", "Parameter", "Action", "Perception", "State", "Reward"} <= keyed
    idx = {(i["labelsOrTypes"][0], tuple(i["properties"]))
           for i in _rows(neo4j_driver, "SHOW INDEXES YIELD labelsOrTypes, properties WHERE labelsOrTypes IS NOT NULL RETURN *", "")}
    for need in [("Perception", ("run", "name")), ("Perception", ("run", "t_ns")), ("State", ("run", "t_ns")),
                 ("Reward", ("run", "t_ns")), ("Action", ("run", "engine"))]:
        assert need in idx, need


def test_a_bad_sequence_rel_is_refused(projector, run_id) -> None:
    head = _synthetic.header(run_id)
    bad = dataclasses.replace(head, config={**head.config, "graph": {"sequence_rel": "NEXT"}})
    with pytest.raises(ConfigError, match="'NEXT'"):
        projector.process_event(0, bad)


def test_no_server_is_a_clear_error() -> None:
    import neo4j

    driver = neo4j.GraphDatabase.driver("bolt://127.0.0.1:1", auth=("neo4j", "x"), connection_timeout=2,
                                          max_transaction_retry_time=0.5)
    try:
        with pytest.raises(Neo4jUnavailableError, match="run 'mhbp project LOG' again"):
            GraphProjector(driver, DB)
    finally:
        driver.close()


class _Proxy:
    """A loopback TCP forwarder to the real server that the test can cut, like a lost server."""

    def __init__(self, host: str, port: int) -> None:
        import socket
        import threading

        self._target = (host, port)
        self._server = socket.create_server(("127.0.0.1", 0))
        self.port = self._server.getsockname()[1]
        self._socks: list = []
        self._lock = threading.Lock()
        self._open = True
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        import socket
        import threading

        while True:
            try:
                client, _ = self._server.accept()
            except OSError:
                return
            if not self._open:
                client.close()
                return
            upstream = socket.create_connection(self._target)
            with self._lock:
                self._socks += [client, upstream]
            for a, b in ((client, upstream), (upstream, client)):
                threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    @staticmethod
    def _pump(src, dst) -> None:  # noqa: ANN001
        try:
            while data := src.recv(65536):
                dst.sendall(data)
        except OSError:
            pass
        finally:
            for s in (src, dst):
                try:
                    s.close()
                except OSError:
                    pass

    def cut(self) -> None:
        import socket

        self._open = False
        try:
            self._server.shutdown(socket.SHUT_RDWR)  # wakes the blocked accept()
        except OSError:
            pass
        self._server.close()
        with self._lock:
            for s in self._socks:
                try:
                    s.shutdown(socket.SHUT_RDWR)
                    s.close()
                except OSError:
                    pass


@pytest.mark.slow
def test_lost_server_is_a_clear_error_and_the_next_run_resumes(projector, neo4j_driver, neo4j_settings, run_id) -> None:
    import neo4j
    from urllib.parse import urlparse

    events = list(_synthetic.events(run_id, 1500, seed=9))
    _feed(projector, events)
    clean = projector.fingerprint(run_id)
    projector.drop(run_id)
    target = urlparse(neo4j_settings.uri)
    proxy = _Proxy(target.hostname, target.port or 7687)
    driver = neo4j.GraphDatabase.driver(f"bolt://127.0.0.1:{proxy.port}", auth=(neo4j_settings.username, neo4j_settings.password),
                                        max_transaction_retry_time=1, connection_timeout=2)
    try:
        p = GraphProjector(driver, DB, batch_size=50)
        with pytest.raises(Neo4jUnavailableError, match=r"lost the Neo4j server .* up to event \d+"):
            for i, e in enumerate(events):
                p.process_event(i, e)
                if i == 700:
                    proxy.cut()
    finally:
        driver.close()
    stored = projector.position(run_id)
    assert stored is not None and 0 < stored < 700
    resumed = GraphProjector(neo4j_driver, DB, batch_size=50)
    _feed(resumed, events)
    assert resumed.fingerprint(run_id) == clean
