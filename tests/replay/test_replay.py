"""``mhbp replay`` on real logs (real MuJoCo, real Neo4j): matching, divergence, refusals, truncation, human tutor."""

from __future__ import annotations

import dataclasses
import json
import socket
from pathlib import Path

import pytest

from mhbp.errors import LogError, ReplayMismatchError
from mhbp.run.record import record, resolve_config
from mhbp.replay.run import SCRATCH_PREFIX, replay, resolve_log
from mhbp.run.tutor import send_reward
from projections.fingerprint import graph_drop, graph_stats
from recorders.events import DecisionMade, FeedbackGiven, InputRejected, JointStates, PerceptionRecorded, RunEnded
from recorders.reader import open_log, read_events
from recorders.writer import LogWriter
from tests.factories.replay_logs import rewrite
from tests.harness import run


@pytest.fixture(scope="module")
def short_log(tmp_path_factory, neo4j_driver, neo4j_settings) -> Path:
    """A 12 s experiment-09 run (it decides early), recorded once for this module."""
    out = tmp_path_factory.mktemp("replay") / "exp09.mcap"
    result = record(resolve_config("experiment-09", sim_seconds=12, tutor="scripted"), 3, out=out,
                    driver=neo4j_driver, database=neo4j_settings.database, handle_sigint=False)
    graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)
    return out


def _replay(path: Path, driver, settings, **kw):
    return replay(path, driver=driver, database=settings.database, **kw)


def _nodes(driver, settings, run: str) -> int:
    labels, _ = graph_stats(driver, settings.database, run)
    return sum(labels.values())


def test_replay_matches_and_leaves_no_scratch_graph(short_log, neo4j_driver, neo4j_settings) -> None:
    events, _ = read_events(short_log)
    result = _replay(short_log, neo4j_driver, neo4j_settings)
    assert result.ok, result.difference
    assert result.compared == result.logged == len(events)
    assert result.events == events, "the replayed events are the log's, header and RunEnded included"
    assert any(isinstance(e, DecisionMade) for e in result.events)
    assert _nodes(neo4j_driver, neo4j_settings, SCRATCH_PREFIX + result.header.run_id) == 0


def test_altered_perception_value_is_named(short_log, tmp_path, neo4j_driver, neo4j_settings) -> None:
    events, _ = read_events(short_log)
    perceptions = [i for i, e in enumerate(events) if isinstance(e, PerceptionRecorded)]
    k = perceptions[len(perceptions) // 2]
    bad = tmp_path / "altered.mcap"
    rewrite(short_log, bad, event=(k, lambda e: dataclasses.replace(e, value=e.value + 1e-9)))
    assert open_log(bad).status().complete, "still a valid, complete MCAP file"
    result = _replay(bad, neo4j_driver, neo4j_settings)
    d = result.difference
    assert d is not None and (d.index, d.kind, d.field) == (k, "perception_recorded", "value")
    assert d.a == events[k].value + 1e-9 and d.b == events[k].value
    assert result.compared == k, "the replay stopped at the divergence"


def test_cli_exit_codes_and_output(short_log, tmp_path, neo4j_env) -> None:
    ok = run("replay", short_log, env=neo4j_env)
    assert ok.code == 0, ok.err
    assert "DecisionEngine - Created a new State node with id=" in ok.out
    assert "number of similar states found:" in ok.out
    for word in ("cycles", "decided", "brainstormed", "babbled", "perceived", "similar", "best paths", "rewards", "pain", "match"):
        assert word in ok.out, word

    events, _ = read_events(short_log)
    k = next(i for i, e in enumerate(events) if isinstance(e, JointStates) and e.t_ns >= 3 * 10**9)
    joint = sorted(events[k].positions)[0]
    bad = tmp_path / "bad.mcap"
    rewrite(short_log, bad, event=(k, lambda e: dataclasses.replace(e, positions={**e.positions, joint: e.positions[joint] + 0.5})))
    diverged = run("replay", "--quiet", bad, env=neo4j_env)
    assert diverged.code == 1
    assert f"diverged at event {k} (joint_states), field positions.{joint}" in diverged.err
    assert "DecisionEngine -" not in diverged.out, "--quiet prints no Decision Engine log"


def test_body_hash_and_version_mismatch_refused_before_replaying(short_log, tmp_path, neo4j_driver, neo4j_settings, neo4j_env) -> None:
    steps: list[int] = []
    body = tmp_path / "body.mcap"
    rewrite(short_log, body, header=lambda h: dataclasses.replace(h, body_sha256="0" * 64))
    with pytest.raises(ReplayMismatchError, match="SHA-256") as info:
        _replay(body, neo4j_driver, neo4j_settings, on_step=lambda s: steps.append(s.sim_ns))
    assert "0" * 64 in info.value.message and info.value.exit_code == 1
    versions = tmp_path / "versions.mcap"
    rewrite(short_log, versions, header=lambda h: dataclasses.replace(h, versions={**h.versions, "mujoco": "0.0.1"}))
    with pytest.raises(ReplayMismatchError, match=r"mujoco: the log was recorded with 0\.0\.1"):
        _replay(versions, neo4j_driver, neo4j_settings, on_step=lambda s: steps.append(s.sim_ns))
    assert steps == [], "nothing was simulated"
    cli = run("replay", "-q", body, env=neo4j_env)
    assert cli.code == 1 and cli.err.count("\n") == 1 and "SHA-256" in cli.err
    assert "events" not in cli.out, "no summary for a refused replay"


def test_altered_config_diverges_at_the_header(short_log, tmp_path, neo4j_driver, neo4j_settings) -> None:
    def change(h):
        config = json.loads(json.dumps(h.config))
        config["decision"]["max_hops"] = config["decision"]["max_hops"] + 1
        return dataclasses.replace(h, config=config)

    bad = tmp_path / "config.mcap"
    rewrite(short_log, bad, header=change)
    d = _replay(bad, neo4j_driver, neo4j_settings).difference
    assert d is not None and (d.index, d.field) == (0, "run_id"), "the run id is a hash of the config"


def test_truncated_log_replays_up_to_its_last_event(short_log, tmp_path, neo4j_driver, neo4j_settings) -> None:
    events = read_events(short_log)[0]
    small = tmp_path / "small.mcap"  # the same log in small chunks, so half the file keeps several
    with LogWriter(small, events[0], chunk_size=4096) as writer:
        for event in events[1:-1]:
            writer.write(event)
        writer.close(events[-1])
    data = small.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    status = open_log(cut).status()
    assert not status.complete and 1 < status.count < len(read_events(short_log)[0])
    result = _replay(cut, neo4j_driver, neo4j_settings)
    assert result.ok, result.difference
    assert result.compared == status.count
    assert any("truncated" in note for note in result.notes)
    assert not isinstance(result.events[-1], RunEnded)


def test_human_tutor_input_is_reapplied(tmp_path, neo4j_driver, neo4j_settings) -> None:
    config = resolve_config("experiment-09", sim_seconds=8, tutor="human")
    announce = tmp_path / "tutor.json"
    out = tmp_path / "human.mcap"
    sent: set[str] = set()

    def on_step(stats) -> None:
        if stats.sim_ns >= 2 * 10**9 and "a" not in sent:
            sent.add("a")
            send_reward(10.0, "arm up", announce=announce)
        if stats.sim_ns >= 5 * 10**9 and "b" not in sent:
            sent.add("b")
            send_reward(-4.0, "arm down", announce=announce)
            port = json.loads(announce.read_text())["port"]
            with socket.create_connection(("127.0.0.1", port)) as conn:
                conn.sendall(b'{"token": "wrong", "type": "reward", "value": 5}\n')
                conn.recv(200)

    result = record(config, 2, out=out, driver=neo4j_driver, database=neo4j_settings.database,
                    on_step=on_step, tutor_announce=announce, handle_sigint=False)
    graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)
    events, _ = read_events(out)
    tutor = [(e.value, e.note) for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
    assert tutor == [(10.0, "arm up"), (-4.0, "arm down")]
    assert sum(isinstance(e, InputRejected) for e in events) == 1
    replayed = _replay(out, neo4j_driver, neo4j_settings)
    assert replayed.ok, replayed.difference
    assert replayed.events == events

    # without the recorded input the same run goes differently: the input really is re-applied
    stripped = tmp_path / "stripped.mcap"
    first = next(i for i, e in enumerate(events) if isinstance(e, FeedbackGiven) and e.source == "tutor")
    rewrite(out, stripped, event=(first, lambda e: dataclasses.replace(e, source="pain")))
    d = _replay(stripped, neo4j_driver, neo4j_settings).difference
    assert d is not None and d.index == first


def test_resolve_log_names() -> None:
    from mhbp.paths import LOGS_DIR

    assert resolve_log("some/where.mcap") == Path("some/where.mcap")
    if (LOGS_DIR / "experiment-08.mcap").exists():
        assert resolve_log("experiment-08") == LOGS_DIR / "experiment-08.mcap"
    with pytest.raises(LogError, match="did you mean 'experiment-08'"):
        resolve_log("experiment-8")


def test_interrupted_log_replays_up_to_where_it_stopped(tmp_path, neo4j_driver, neo4j_settings) -> None:
    flag: list[int] = []
    out = tmp_path / "stopped.mcap"

    def on_step(stats) -> None:
        if stats.sim_ns >= 3_300_000_000 and not flag:
            flag.append(stats.sim_ns)

    result = record(resolve_config("experiment-08", sim_seconds=10, tutor="scripted"), 5, out=out,
                    driver=neo4j_driver, database=neo4j_settings.database, on_step=on_step,
                    stop=lambda: bool(flag), handle_sigint=False)
    graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)
    events, status = read_events(out)
    assert status.ended == "interrupted" and events[-1].t_ns < 10 * 10**9
    replayed = _replay(out, neo4j_driver, neo4j_settings)
    assert replayed.ok, replayed.difference
    assert replayed.events == events, "the replay stopped at the same instant and wrote the same RunEnded"
    assert any("interrupted" in note for note in replayed.notes)
