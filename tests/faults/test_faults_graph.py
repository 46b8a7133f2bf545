"""Neo4j faults through the real ``mhbp`` entry point: a server that is down, wrong credentials, a
missing database, a URI that is not Bolt — one ``error:`` line, a non-zero exit, nothing written;
and a log the projector or the replay refuses leaves no node of its run in the graph.

Uses the dev Neo4j (``neo4j_settings``) with fresh run ids, deleted afterwards.
"""

from __future__ import annotations

import dataclasses
import random
from collections.abc import Iterator
from pathlib import Path

import pytest

from projections.fingerprint import graph_drop, graph_stats
from recorders.reader import open_log, read_events
from tests.faults import fault_logs as fl
from tests.harness import DEAD_NEO4J_URI, neo4j_env, run

pytestmark = pytest.mark.mujoco  # records and replays logs in child processes


@pytest.fixture(scope="module")
def graph_env(neo4j_settings) -> dict[str, str]:
    return neo4j_env(neo4j_settings)


@pytest.fixture(scope="module")
def recorded(graph_env, neo4j_driver, neo4j_settings, tmp_path_factory) -> Iterator[Path]:
    """A real 4 s recording (atlas, no tutor) under a seed no other test uses; its graph is dropped after."""
    out = tmp_path_factory.mktemp("fault-graph") / "real.mcap"
    seed = random.SystemRandom().randrange(10**6, 10**9)
    result = run("record", "baseline", "--tutor", "none", "--sim-seconds", "4", "--seed", seed, "-q", "-o", out,
                  env=graph_env)
    assert result.code == 0, result.err
    run_id = open_log(out).header.run_id
    try:
        yield out
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, run_id)


def _renamed(log: Path, run_id: str) -> tuple:
    events, _ = read_events(log)
    return dataclasses.replace(events[0], run_id=run_id), events[1:]


def _nodes(driver, settings, run_id: str) -> dict[str, int]:
    return graph_stats(driver, settings.database, run_id)[0]


def test_project_refuses_a_newer_or_unknown_or_damaged_log_and_writes_no_node(
    graph_env, neo4j_driver, neo4j_settings, run_id: str, tmp_path: Path
) -> None:
    header, events = fl.sample_events(run_id)
    logs = {
        "schema version 99": fl.newer_version(tmp_path / "newer.mcap", header, events),
        "unknown event kind 'tutor_gesture'": fl.unknown_kind(tmp_path / "kind.mcap", header, events),
        "bad CRC in chunk": fl.bad_chunk_crc(fl.write_log(tmp_path / "good.mcap", header, events), tmp_path / "crc.mcap"),
    }
    tables = tmp_path / "tables"
    try:
        for needle, log in logs.items():
            line = run("project", "--no-progress", "--tables", tables, log, env=graph_env).one_error_line()
            assert needle in line and str(log) in line, line
            assert _nodes(neo4j_driver, neo4j_settings, run_id) == {}, "no half-projected graph"
            assert not tables.exists(), "no tables either"
        ok = run("project", "--no-progress", tmp_path / "good.mcap", env=graph_env)
        assert ok.code == 0, ok.err
        assert _nodes(neo4j_driver, neo4j_settings, run_id)["Run"] == 1, "the same run projects once the log is good"
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, run_id)


def test_project_with_tables_into_a_file_writes_no_node(
    graph_env, neo4j_driver, neo4j_settings, run_id: str, tmp_path: Path
) -> None:
    """The tables would fail after the graph's flush: the path is checked before anything is written."""
    log = fl.sample_log(tmp_path / "run.mcap", run_id)
    a_file = tmp_path / "tables.parquet"
    a_file.write_bytes(b"not a folder")
    line = run("project", "--no-progress", "--tables", a_file, log, env=graph_env).one_error_line()
    assert f"--tables {a_file}: {a_file} is a file, not a folder" in line
    assert _nodes(neo4j_driver, neo4j_settings, run_id) == {}
    assert a_file.read_bytes() == b"not a folder"


def test_replay_refuses_a_newer_log_before_touching_the_graph(
    recorded: Path, graph_env, neo4j_driver, neo4j_settings, run_id: str, tmp_path: Path
) -> None:
    header, events = _renamed(recorded, run_id)
    log = fl.newer_version(tmp_path / "newer.mcap", header, events)
    line = run("replay", "-q", log, env=graph_env).one_error_line()
    assert str(log) in line and "joint_states event has schema version 99" in line, line
    assert _nodes(neo4j_driver, neo4j_settings, "replay-" + run_id) == {}
    assert _nodes(neo4j_driver, neo4j_settings, run_id) == {}


def test_replay_of_a_truncated_recording_works_and_says_so(recorded: Path, graph_env, tmp_path: Path) -> None:
    log = fl.truncated(recorded, tmp_path / "cut.mcap")
    kept = open_log(log).status().count
    result = run("replay", "-q", log, env=graph_env)
    assert result.code == 0, result.out + result.err
    assert "the log is truncated" in result.out and f"all {kept} events equal the log's" in result.out


# (environment change, what the one line must contain)
BAD_SERVERS = {
    "down": ({"NEO4J_URI": DEAD_NEO4J_URI}, ["no Neo4j answers at " + DEAD_NEO4J_URI, "Connection refused"]),
    "wrong password": ({"NEO4J_PASSWORD": "not-the-password"}, ["refused the credentials of user"]),
    "unknown user": ({"NEO4J_USERNAME": "nobody-here"}, ["refused the credentials of user 'nobody-here'"]),
    "missing database": ({"NEO4J_DATABASE": "nosuchdb"}, ["has no database 'nosuchdb'", "NEO4J_DATABASE"]),
    "http URI": ({"NEO4J_URI": "http://127.0.0.1:7474"}, ["NEO4J_URI 'http://127.0.0.1:7474' is not a Bolt address"]),
    "no scheme": ({"NEO4J_URI": "127.0.0.1:7687"}, ["is not a Bolt address", "bolt://127.0.0.1:7687"]),
    "bad port": ({"NEO4J_URI": "bolt://127.0.0.1:notaport"}, ["bolt://127.0.0.1:notaport"]),
}


# every bad server with `project`; the graph commands with the three a user meets most (the URI
# checks are one function for every command)
SERVER_CASES = [("project", s) for s in BAD_SERVERS] + [
    (c, s) for c in ("graph stats", "graph drop") for s in ("down", "wrong password", "missing database")
]


@pytest.mark.parametrize(("command", "server"), SERVER_CASES, ids=[f"{c}-{s}".replace(" ", "_") for c, s in SERVER_CASES])
def test_a_bad_server_is_one_line_and_nothing_is_written(
    graph_env, tmp_path: Path, run_id: str, server: str, command: str
) -> None:
    change, needles = BAD_SERVERS[server]
    tables = tmp_path / "tables"
    log = fl.sample_log(tmp_path / "run.mcap", run_id)
    args = {"project": ["project", "--no-progress", "--tables", tables, log],
            "graph stats": ["graph", "stats", run_id],
            "graph drop": ["graph", "drop", run_id]}[command]
    result = run(*args, env={**graph_env, **change})
    line = result.one_error_line()
    assert all(n in line for n in needles), line
    assert result.out == ""
    assert not tables.exists(), "the tables are not written when the graph cannot be"


def test_replay_with_the_neo4j_memory_and_neo4j_down_is_one_line(recorded: Path) -> None:
    """``--memory neo4j`` reads a scratch graph, so it needs the server (the default replay does not)."""
    line = run("replay", "-q", "--memory", "neo4j", recorded, env={"NEO4J_URI": DEAD_NEO4J_URI}).one_error_line()
    assert "no Neo4j answers at " + DEAD_NEO4J_URI in line


def test_graph_commands_on_a_run_that_is_not_there(graph_env, run_id: str) -> None:
    for command in ("stats", "fingerprint"):
        line = run("graph", command, run_id, env=graph_env).one_error_line()
        assert f"run {run_id!r} is not in the graph" in line


@pytest.mark.parametrize("command", ["stats", "fingerprint", "drop"])
def test_graph_commands_never_start_a_stopped_local_server(tmp_path: Path, command: str) -> None:
    """Without NEO4J_URI the graph commands use the local server of 'mhbp db'; a stopped one is said to
    be stopped in one line (how to start it), not started behind the user's back and left running."""
    home = tmp_path / "data"
    result = run("graph", command, "some-run", env={"NEO4J_URI": "", "XDG_DATA_HOME": str(home)})
    line = result.one_error_line()
    assert "the local Neo4j is not running" in line and "mhbp db start" in line, line
    status = run("db", "status", env={"NEO4J_URI": "", "XDG_DATA_HOME": str(home)})
    assert "stopped" in status.output and not (home / "mhbp" / "neo4j" / "data").exists(), status.output
