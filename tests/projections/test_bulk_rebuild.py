"""``mhbp project --rebuild`` on a real Neo4j of this module's own (a rebuild replaces the whole database).

One server for the module, in a private home on free ports. Every shipped log, a 20-log sweep
(seeded synthetic runs: both chain types, CREATED, GenericSEQUENCE) and a log whose Rewards come
after a State of the same instant with a higher id (projected one event per transaction, so the
projector takes its chain-insert path) are first projected one by one with ``mhbp project``; one
rebuild from all of them must then give every run the same fingerprint and position, so that
``mhbp project LOG`` afterwards applies nothing. The
refusals (no ``--yes``, a truncated, tampered or duplicated log, a remote server) and the failures
(an import that fails, a rebuilt database that does not come up) must leave the database as it
was: the same runs with the same fingerprints, the same server process where nothing was stopped.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from mhbp import paths
from mhbp.errors import ServerError
from mhbp.graphdb import server as neo4j_server
from mhbp.graphdb.connect import open_driver
from mhbp.graphdb.server import ServerConfig
from mhbp.run.lease import RunLease
from projections import bulk_rebuild
from projections.fingerprint import graph_fingerprint
from projections.graph import GraphProjector
from recorders.events import FeedbackGiven, MacroActionCreated, MicroCall, PerceptionRecorded, RunEnded, StateCreated
from recorders.reader import open_log
from tests.factories import synthetic as _synthetic
from tests.factories.queries import TEST_QUERIES
from tests.harness import free_port, invoke

pytestmark = [pytest.mark.neo4j, pytest.mark.slow, pytest.mark.timeout(1800)]  # its own server, restarted by each rebuild

SHIPPED = sorted(paths.LOGS_DIR.glob("*.mcap"))
SWEEP = 20
OPTIONS = (
    {"sequence_rel": "SEQUENCE"},
    {"sequence_rel": "SpecificSEQUENCE", "created_rel": True},
    {"sequence_rel": "SEQUENCE", "created_rel": True, "generic_sequence": True},
    {"sequence_rel": "SpecificSEQUENCE", "generic_sequence": True},
)


def _config(base: Path) -> ServerConfig:
    bolt = free_port()
    http = free_port()
    while http == bolt:
        http = free_port()
    return ServerConfig(home=base / "mhbp" / "neo4j", cache=paths.cache_dir(), bolt_port=bolt, http_port=http)


def _env(cfg: ServerConfig) -> dict[str, str | None]:
    """The CLI's environment for this server: its home and ports, and no NEO4J_URI."""
    return {"XDG_DATA_HOME": str(cfg.home.parent.parent), "MHBP_BOLT_PORT": str(cfg.bolt_port),
            "MHBP_HTTP_PORT": str(cfg.http_port), "NEO4J_URI": None}


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerConfig]:
    cfg = _config(tmp_path_factory.mktemp("xdg-data"))
    neo4j_server.start_server(cfg, progress=lambda _m: None)
    yield cfg
    neo4j_server.stop_server(cfg)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """20 logs like a sweep's folder: seeds × graph options, sizes 300…1250."""
    folder = tmp_path_factory.mktemp("sweep")
    for seed in range(SWEEP):
        run = f"sweep-s{seed}"
        _synthetic.write_log(folder / f"{run}.mcap", _synthetic.events(run, 300 + 50 * seed, seed=seed, **OPTIONS[seed % len(OPTIONS)]))
    return folder


@pytest.fixture(scope="module")
def ties(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Each step logs an Action, its Perception, a State and then a Reward of the same instant whose id
    is lower than the State's: in (t_ns, id) order the Reward comes first in both chains."""
    events: list = [_synthetic.header("ties", 3, created_rel=True, generic_sequence=True)]
    for k in range(60):
        t, a = (k + 1) * 250_000_000, 4 * k + 1
        call = MicroCall("function_0005", {"motor": "RArmEly"})
        events += [
            MacroActionCreated(t_ns=t, action_id=a, engine="babbling", calls=(call,), direction="in"),
            PerceptionRecorded(t_ns=t, perception_id=a + 1, name="RArmEly", value=0.01 * k, action_id=a),
            StateCreated(t_ns=t, state_id=a + 3, perception_ids=(a + 1,), values={"RArmEly": 0.01 * k}, action_ids=(a,)),
            FeedbackGiven(t_ns=t, reward_id=a + 2, value=1.0 if k % 3 else -0.5, source="tutor", note="tie", action_id=a),
        ]
    events.append(RunEnded(t_ns=61 * 250_000_000, reason="completed"))
    return _synthetic.write_log(tmp_path_factory.mktemp("ties") / "ties.mcap", iter(events))


def _graph(cfg: ServerConfig) -> dict[str, tuple[str, int | None]]:
    """Every run in the database → (its fingerprint, its projection position)."""
    settings = neo4j_server.local_settings(start=False, cfg=cfg)
    driver = open_driver(settings)
    try:
        records, _, _ = driver.execute_query(TEST_QUERIES.load("graph_run_ids"), database_=settings.database)
        projector = GraphProjector(driver, settings.database)
        return {r["run"]: (graph_fingerprint(driver, settings.database, r["run"]), projector.position(r["run"]))
                for r in records}
    finally:
        driver.close()


def _pid(cfg: ServerConfig) -> int | None:
    return neo4j_server.server_status(cfg).pid


def _run_id(log: Path) -> str:
    return open_log(log).header.run_id


@dataclass(frozen=True)
class Projected:
    logs: list[Path]
    graph: dict[str, tuple[str, int | None]]
    """Run → (fingerprint, position) after ``mhbp project`` of each log alone."""
    extra: str
    """A run projected before the rebuild but not rebuilt."""


@pytest.fixture(scope="module")
def projected(server: ServerConfig, sweep: Path, ties: Path, tmp_path_factory: pytest.TempPathFactory) -> Projected:
    logs = [*SHIPPED, *sorted(sweep.glob("*.mcap")), ties]
    extra = _synthetic.write_log(tmp_path_factory.mktemp("extra") / "extra.mcap", _synthetic.events("not-rebuilt", 200, seed=99))
    for log in [*logs, extra]:
        one_by_one = ("--batch-size", "1") if log == ties else ()
        done = invoke("project", log, "--no-progress", *one_by_one, env=_env(server))
        assert done.code == 0, done.output
    graph = _graph(server)
    assert len(graph) == len(logs) + 1
    return Projected(logs, graph, "not-rebuilt")


@dataclass(frozen=True)
class Rebuilt:
    output: str
    graph: dict[str, tuple[str, int | None]]


@pytest.fixture(scope="module")
def rebuilt(server: ServerConfig, projected: Projected, sweep: Path, ties: Path) -> Rebuilt:
    done = invoke("project", "--rebuild", paths.LOGS_DIR, sweep, ties, "--yes", "--no-progress", env=_env(server))
    assert done.code == 0, done.output
    return Rebuilt(done.output, _graph(server))


def test_rebuild_gives_every_run_the_fingerprint_of_its_own_projection(projected: Projected, rebuilt: Rebuilt) -> None:
    assert len(projected.logs) == len(SHIPPED) + SWEEP + 1 and len(SHIPPED) >= 12
    runs = {_run_id(log) for log in projected.logs}
    assert set(rebuilt.graph) == runs  # the run that was not rebuilt is gone: the whole graph was replaced
    assert projected.extra not in rebuilt.graph
    differ = sorted(run for run in runs if rebuilt.graph[run] != projected.graph[run])
    assert not differ, [(run, projected.graph[run], rebuilt.graph[run]) for run in differ]
    assert f"logs:   {len(runs)} (" in rebuilt.output and "each projected up to its log's last event" in rebuilt.output


def test_a_later_project_applies_nothing(server: ServerConfig, projected: Projected, rebuilt: Rebuilt) -> None:
    for log in projected.logs:
        last = open_log(log).status().count - 1
        done = invoke("project", log, "--no-progress", env=_env(server))
        assert done.code == 0, done.output
        assert f"already projected up to event {last}: nothing to do" in done.output, (log, done.output)
        assert "notice" not in done.output
    assert _graph(server) == rebuilt.graph


def _refused(server: ServerConfig, *args: object) -> str:
    """Run a rebuild that must be refused; the database and the server process must stay as they were."""
    before, pid = _graph(server), _pid(server)
    done = invoke("project", "--rebuild", *args, "--no-progress", env=_env(server))
    line = done.one_error_line()
    assert _pid(server) == pid and _graph(server) == before
    return line


def test_rebuild_refuses_without_yes(server: ServerConfig, sweep: Path) -> None:
    line = _refused(server, sweep)
    assert "replaces the whole graph of the local Neo4j" in line and "--yes" in line


def test_rebuild_refuses_a_truncated_log(server: ServerConfig, sweep: Path, tmp_path: Path) -> None:
    whole = sorted(sweep.glob("*.mcap"))[-1]
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole.read_bytes()[: whole.stat().st_size * 2 // 3])
    line = _refused(server, SHIPPED[0], cut, "--yes")
    assert str(cut) in line and "truncated" in line and "complete logs only" in line


def test_rebuild_refuses_a_tampered_log(server: ServerConfig, sweep: Path, tmp_path: Path) -> None:
    data = bytearray(sorted(sweep.glob("*.mcap"))[-1].read_bytes())
    data[len(data) // 3] ^= 0x10  # one bit inside a chunk
    bad = tmp_path / "tampered.mcap"
    bad.write_bytes(bytes(data))
    line = _refused(server, SHIPPED[0], bad, "--yes")
    assert str(bad) in line and "damaged" in line


def test_rebuild_refuses_two_logs_of_one_run(server: ServerConfig, tmp_path: Path) -> None:
    copy = tmp_path / "copy.mcap"
    shutil.copyfile(SHIPPED[0], copy)
    line = _refused(server, SHIPPED[0], copy, "--yes")
    assert str(copy) in line and str(SHIPPED[0]) in line and "one log per run" in line


def test_rebuild_refuses_a_remote_server(server: ServerConfig) -> None:
    before, pid = _graph(server), _pid(server)
    done = invoke("project", "--rebuild", SHIPPED[0], "--yes", "--no-progress",
                  env={**_env(server), "NEO4J_URI": "bolt://127.0.0.1:1"})
    line = done.one_error_line()
    assert "NEO4J_URI" in line and "bolt://127.0.0.1:1" in line and "cannot be bulk-imported" in line
    assert _pid(server) == pid and _graph(server) == before


def test_rebuild_refuses_while_a_recording_holds_a_lease(server: ServerConfig) -> None:
    """A live recording's lease (mhbp.run.lease, as 'mhbp record' takes it): the server must not stop under it."""
    settings = neo4j_server.local_settings(start=False, cfg=server)
    driver = open_driver(settings)
    try:
        with RunLease(driver, settings.database, "recording-now"):
            line = _refused(server, SHIPPED[0], "--yes")
    finally:
        driver.close()
    assert "run 'recording-now' is being recorded into the local Neo4j right now" in line and "wait" in line


def test_a_failed_import_leaves_the_database_as_it_was(server: ServerConfig, monkeypatch: pytest.MonkeyPatch) -> None:
    """The real importer fails on a node file made bad after writing; the server, stopped meanwhile,
    runs again on the untouched database."""
    real = bulk_rebuild.write_files

    def spoiled(runs, folder, on_run=None):  # noqa: ANN001, ANN202
        files = real(runs, folder, on_run)
        with open(files.nodes["Perception"][1], "a", encoding="utf-8") as out:
            out.write('not-a-number,"x",1,2,"n",0.5,"motor",\n')
        return files

    monkeypatch.setattr(bulk_rebuild, "write_files", spoiled)
    before = _graph(server)
    with pytest.raises(ServerError, match="bulk importer failed .*Not an integer.*the database was not changed"):
        bulk_rebuild.rebuild([SHIPPED[0]], server)
    assert neo4j_server.server_status(server).running and _graph(server) == before
    assert not (server.home / "rebuild").exists()
    assert (server.logs_dir / "rebuild-import.log").is_file()


def test_a_rebuilt_database_that_fails_is_swapped_back(server: ServerConfig, monkeypatch: pytest.MonkeyPatch) -> None:
    """A staged store spoiled after the import: the server comes up without the database, the old one is put back."""
    real = bulk_rebuild.importer.run_import

    def spoiled(cfg, staging, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        report = real(cfg, staging, *args, **kwargs)
        for store in staging.staged("databases").glob("neostore*.db"):
            store.write_bytes(b"\x00not a store\x00" * 64)
        return report

    monkeypatch.setattr(bulk_rebuild.importer, "run_import", spoiled)
    before = _graph(server)
    with pytest.raises(ServerError, match="the previous database is back in place and running"):
        bulk_rebuild.rebuild([SHIPPED[0]], server)
    assert neo4j_server.server_status(server).running
    assert _graph(server) == before
    assert not (server.home / "rebuild").exists()
