"""Integration tests of the local Neo4j that ``mhbp db`` manages: a real server, started here.

A second instance runs in a temporary home on free ports (the installed jars in the cache are
shared, so nothing is downloaded again when the cache is warm).
"""

from __future__ import annotations

import json
import os
import socket
import stat
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import pytest

from mhbp import paths
from mhbp.graphdb import server as neo4j_server
from tests.harness import invoke
from mhbp.errors import Neo4jUnavailableError, ServerError
from mhbp.graphdb.connect import open_driver
from mhbp.graphdb.settings import Neo4jSettings
from mhbp.cypher import load
from mhbp.graphdb.server import ServerConfig
from tests.factories.queries import TEST_QUERIES

pytestmark = [pytest.mark.neo4j, pytest.mark.timeout(600)]  # installs and starts Neo4j servers of its own (minutes when cold)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _config(base: Path) -> ServerConfig:
    """A small server whose home is where ``XDG_DATA_HOME=base`` puts it."""
    bolt = _free_port()
    http = _free_port()
    while http == bolt:
        http = _free_port()
    return ServerConfig(
        home=base / "mhbp" / "neo4j", cache=paths.cache_dir(), bolt_port=bolt, http_port=http,
        heap_initial="256m", heap_max="1g", pagecache="128m", transaction_total_max="600m", transaction_max="300m",
    )


def _env(cfg: ServerConfig) -> dict[str, str]:
    return {
        "XDG_DATA_HOME": str(cfg.home.parent.parent),
        "MHBP_BOLT_PORT": str(cfg.bolt_port),
        "MHBP_HTTP_PORT": str(cfg.http_port),
    }


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerConfig]:
    cfg = _config(tmp_path_factory.mktemp("xdg-data"))
    neo4j_server.start_server(cfg, progress=lambda _m: None)
    yield cfg
    neo4j_server.stop_server(cfg)


def _listening(pid: int) -> list[tuple[str, int]]:
    """(hex local address, port) of every TCP socket in LISTEN state owned by ``pid``."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state == "0A" and inode in inodes:
                address, port = local.split(":")
                found.append((address, int(port, 16)))
    return found


LOOPBACK = {
    "0100007F",  # 127.0.0.1 in /proc/net/tcp
    "0000000000000000FFFF00000100007F",  # ::ffff:127.0.0.1 in /proc/net/tcp6
    "00000000000000000000000001000000",  # ::1
}


@pytest.mark.slow
def test_write_and_read_through_the_driver(server: ServerConfig, run_id: str) -> None:
    settings = neo4j_server.local_settings(start=False, cfg=server)
    assert settings.uri == f"bolt://127.0.0.1:{server.bolt_port}"
    driver = open_driver(settings)
    try:
        driver.execute_query(TEST_QUERIES.load("db_probe_write"), run=run_id, value=42, database_=settings.database)
        records, _, _ = driver.execute_query(TEST_QUERIES.load("db_probe_read"), run=run_id, database_=settings.database)
        assert [r["value"] for r in records] == [42]
        records, _, _ = driver.execute_query(load("db_apoc_version"), database_=settings.database)
        assert records[0]["version"] == neo4j_server.APOC_VERSION
    finally:
        driver.execute_query(TEST_QUERIES.load("db_probe_delete"), run=run_id, database_=settings.database)
        driver.close()


def test_the_server_caps_transaction_memory(server: ServerConfig) -> None:
    """All transactions together and any one of them get the caps of the config (mhbp/graphdb/conf.py)."""
    settings = neo4j_server.local_settings(start=False, cfg=server)
    driver = open_driver(settings)
    try:
        records, _, _ = driver.execute_query(TEST_QUERIES.load("db_memory_settings"), database_=settings.database)
    finally:
        driver.close()
    assert {r["name"]: r["value"] for r in records} == {
        "db.memory.transaction.max": "300.00MiB", "dbms.memory.transaction.total.max": "600.00MiB"}


def test_listens_on_loopback_only(server: ServerConfig) -> None:
    st = neo4j_server.server_status(server)
    assert st.running and st.pid is not None
    sockets = _listening(st.pid)
    ports = {port for _, port in sockets}
    assert {server.bolt_port, server.http_port} <= ports
    assert all(address in LOOPBACK for address, _ in sockets), sockets


def test_password_file_is_private_and_never_logged(server: ServerConfig) -> None:
    mode = stat.S_IMODE(server.password_file.stat().st_mode)
    assert mode == 0o600
    password = neo4j_server.read_password(server)
    assert len(password) >= 20
    written = [p for p in server.home.rglob("*") if p.is_file() and p != server.password_file and "data" not in p.parts]
    assert any(p.parent == server.logs_dir for p in written)
    for path in written:
        assert password.encode() not in path.read_bytes(), f"the password appears in {path}"


def test_second_start_says_it_is_running(server: ServerConfig) -> None:
    before = neo4j_server.server_status(server).pid
    said: list[str] = []
    st = neo4j_server.start_server(server, progress=said.append)
    assert st.pid == before
    assert any("already running" in m for m in said), said


def test_cli_status_shows_uri_version_pid_and_data(server: ServerConfig) -> None:
    result = invoke("db", "status", env=_env(server))
    assert result.code == 0, result.output
    assert f"bolt://127.0.0.1:{server.bolt_port}" in result.output
    assert neo4j_server.NEO4J_VERSION in result.output
    assert str(neo4j_server.server_status(server).pid) in result.output
    assert str(server.data_dir) in result.output


def test_wrong_password_is_a_clear_error(server: ServerConfig) -> None:
    wrong = Neo4jSettings(uri=f"bolt://127.0.0.1:{server.bolt_port}", username="neo4j", password="not-the-password")
    with pytest.raises(Neo4jUnavailableError, match="refused the credentials"):
        open_driver(wrong)


def test_port_already_taken(tmp_path: Path) -> None:
    cfg = _config(tmp_path)
    with socket.socket() as holder:
        holder.bind(("127.0.0.1", cfg.bolt_port))
        holder.listen()
        with pytest.raises(ServerError, match=f"port {cfg.bolt_port} on 127.0.0.1 is already taken"):
            neo4j_server.start_server(cfg, progress=lambda _m: None)
        result = invoke("db", "start", env=_env(cfg))
    assert result.code != 0
    assert f"port {cfg.bolt_port}" in result.output
    assert not cfg.state_file.exists()


def test_missing_java(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("JAVA_HOME", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty-bin"))
    with pytest.raises(ServerError, match="needs Java 17 or newer, but no 'java' was found"):
        neo4j_server.start_server(_config(tmp_path), progress=lambda _m: None)


def test_old_java(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    java = tmp_path / "jdk11" / "bin" / "java"
    java.parent.mkdir(parents=True)
    java.write_text('#!/bin/sh\necho \'openjdk version "11.0.22" 2024-01-16\' >&2\n')
    java.chmod(0o755)
    monkeypatch.setenv("JAVA_HOME", str(tmp_path / "jdk11"))
    with pytest.raises(ServerError, match="is Java 11"):
        neo4j_server.start_server(_config(tmp_path), progress=lambda _m: None)


def test_server_that_dies_at_start_names_its_log(tmp_path: Path) -> None:
    cfg = replace(_config(tmp_path), pagecache="200g")  # more than the machine has: Neo4j refuses to start
    with pytest.raises(ServerError, match="stopped while starting") as caught:
        neo4j_server.start_server(cfg, progress=lambda _m: None)
    assert str(cfg.console_log) in caught.value.message
    assert "memory" in caught.value.message.lower()
    assert not neo4j_server.server_status(cfg).running


def _cache_without_class_archive(base: Path) -> Path:
    """A cache holding the installed jars (linked, not copied) but no class archive: a first start."""
    from mhbp.graphdb.install import ensure_installed, install_root

    installed = ensure_installed(paths.cache_dir(), lambda _m: None).root
    cache = base / "cache"
    root = install_root(cache)
    root.mkdir(parents=True)
    for entry in installed.iterdir():
        if entry.name != "cds":
            (root / entry.name).symlink_to(entry)
    return cache


@pytest.mark.slow
def test_first_start_that_dies_quotes_the_cause_not_the_class_archive_warnings(tmp_path: Path) -> None:
    cfg = replace(_config(tmp_path), pagecache="200g", cache=_cache_without_class_archive(tmp_path))
    with pytest.raises(ServerError, match="stopped while starting") as caught:
        neo4j_server.start_server(cfg, progress=lambda _m: None)
    assert "[warning][cds]" in cfg.console_log.read_text()  # the JVM did print its archive chatter
    assert "memory" in caught.value.message.lower()
    assert "[cds]" not in caught.value.message


def test_error_picker_skips_jvm_warnings_in_a_real_first_start_log() -> None:
    from mhbp.graphdb.proc import last_error

    sample = Path(__file__).parent / "data" / "console-first-start-no-cds.log"
    reason = last_error(sample)
    assert reason.startswith("2026-12-15 08:56:48.621+0000 ERROR Invalid memory configuration"), reason
    assert "[cds]" not in reason


def test_error_picker_prefers_the_root_cause_and_an_error_line(tmp_path: Path) -> None:
    from mhbp.graphdb.proc import last_error

    log = tmp_path / "console.log"
    log.write_text("INFO starting\nWARN could not find optional plugin\nERROR Failed to bind port\n[1.0s][warning][cds] Skipping x: Failed verification\n")
    assert last_error(log) == "ERROR Failed to bind port"
    log.write_text("ERROR boom\njava.lang.RuntimeException: outer\nCaused by: java.io.IOException: disk\n[2.0s][warning][cds] noise\n")
    assert last_error(log) == "Caused by: java.io.IOException: disk"


@pytest.mark.slow
def test_server_gets_a_minimal_environment_without_secrets(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("NEO4J_PASSWORD", "caller-secret-1234")
    monkeypatch.setenv("MHBP_TEST_UNRELATED", "x")
    monkeypatch.setenv("LC_ALL", "C.UTF-8")
    cfg = _config(tmp_path)
    status = neo4j_server.start_server(cfg, progress=lambda _m: None)
    try:
        raw = Path(f"/proc/{status.pid}/environ").read_bytes()
        env = dict(item.split("=", 1) for item in raw.decode(errors="replace").split("\0") if "=" in item)
    finally:
        neo4j_server.stop_server(cfg)
    assert "caller-secret-1234" not in raw.decode(errors="replace")
    assert "NEO4J_PASSWORD" not in env and "MHBP_TEST_UNRELATED" not in env
    assert env["NEO4J_HOME"] == str(cfg.home) and env["LC_ALL"] == "C.UTF-8" and env["PATH"] == os.environ["PATH"]
    assert set(env) <= {*neo4j_server._ENV_ALLOWED, "NEO4J_HOME", "NEO4J_CONF"} | {k for k in env if k.startswith("LC_")}


@pytest.mark.slow
def test_stop_then_reset(server: ServerConfig) -> None:
    pid = neo4j_server.server_status(server).pid
    state = json.loads(server.state_file.read_text())
    args = Path(f"/proc/{pid}/cmdline").read_bytes().decode().split("\0")
    assert f"-XX:SharedArchiveFile={state['cds_archive']}" in args or f"-XX:ArchiveClassesAtExit={state['cds_dump']}" in args
    assert "stopped" in neo4j_server.stop_server(server)
    assert Path(state["cds_archive"]).is_file()  # a clean stop leaves the class archive for the next start
    assert state["cds_dump"] is None or not Path(state["cds_dump"]).exists()
    st = neo4j_server.server_status(server)
    assert not st.running
    assert not Path(f"/proc/{pid}").exists() or "CommunityEntryPoint" not in Path(f"/proc/{pid}/cmdline").read_text(errors="replace")
    assert neo4j_server.stop_server(server) == "Neo4j is not running."
    refused = invoke("db", "reset", env=_env(server), input="n\n")
    assert refused.code != 0
    assert "Delete every graph in" in refused.output
    assert server.data_dir.is_dir() and server.password_file.is_file()
    result = invoke("db", "reset", "--yes", env=_env(server))
    assert result.code == 0, result.output
    assert not server.data_dir.exists() and not server.password_file.exists()


def test_bad_port_variable(tmp_path: Path) -> None:
    env = {"XDG_DATA_HOME": str(tmp_path), "MHBP_BOLT_PORT": "bolt", "MHBP_HTTP_PORT": str(_free_port())}
    result = invoke("db", "start", env=env)
    assert result.code != 0
    assert "MHBP_BOLT_PORT='bolt' is not a TCP port" in result.output
    assert not (tmp_path / "mhbp").exists()


@pytest.mark.slow
@pytest.mark.mujoco  # the child records a simulated body
def test_a_recording_whose_server_dies_ends_with_one_line_naming_its_log(tmp_path: Path) -> None:
    """Neo4j killed mid-run: the recorder gives up after its bounded retries (see mhbp.graphdb.connect),
    prints one line without the driver's retry warnings, and keeps the partial log (exit code 2)."""
    import signal

    from recorders.events import RunEnded
    from recorders.reader import read_events
    from tests.harness import spawn

    cfg = _config(tmp_path)
    status = neo4j_server.start_server(cfg, progress=lambda _m: None)
    out = tmp_path / "doomed.mcap"
    partial = Path(str(out) + ".partial")
    env = {"NEO4J_URI": status.uri, "NEO4J_USERNAME": "neo4j", "NEO4J_PASSWORD": neo4j_server.read_password(cfg),
           "NEO4J_DATABASE": "neo4j", "XDG_DATA_HOME": str(tmp_path / "child")}

    def projected() -> bool:  # a first batch of events written live into the doomed server's graph
        with open_driver(Neo4jSettings(status.uri, "neo4j", env["NEO4J_PASSWORD"])) as driver:
            records, _, _ = driver.execute_query(load("graph_position"), run="doomed", database_="neo4j")
        return bool(records) and (records[0]["position"] or 0) > 5

    try:
        # not paced: the live graph is written a batch of events at a time, so batches come quickly
        with spawn("record", "baseline", "--sim-seconds", "20000", "-q", "-o", out, "--run-id", "doomed", env=env) as child:
            child.wait_for(projected, "events projected into the graph")
            os.kill(status.pid, signal.SIGKILL)
            done = child.finish()  # bounded by the harness; the recorder's own bound is about 15 s
    finally:
        neo4j_server.stop_server(cfg)
    line = done.one_error_line()
    assert done.code == 2 and "Neo4j" in line and str(partial) in line and "retried" not in done.err
    events, _ = read_events(partial)
    assert events[0].run_id == "doomed" and len(events) > 1
    assert isinstance(events[-1], RunEnded) and events[-1].reason.startswith("error: ")
