"""``mhbp record`` and ``mhbp tutor`` as a user runs them: real processes, signals and sockets."""

from __future__ import annotations

import os
import re
import signal
import subprocess
from pathlib import Path

import pytest

from mhbp.errors import MhbpError
from recorders.events import FeedbackGiven, RunEnded
from projections.graph import GraphProjector
from recorders.reader import read_events
from tests.harness import run, spawn

pytestmark = pytest.mark.mujoco  # child processes record a simulated body


def _flushed(partial: Path) -> list:
    """The events in a running recording's flushed chunks (none before the first whole chunk)."""
    try:
        return read_events(partial)[0]
    except (MhbpError, FileNotFoundError):
        return []


def test_record_writes_a_log_and_a_summary(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "x.mcap"
    done = run("record", "baseline", "--sim-seconds", "3", "--seed", "2", "-q", "-o", out, "--run-id", run_id, env=neo4j_env)
    assert done.code == 0, done.err
    assert f"run      {run_id}" in done.out and "events" in done.out and "real-time factor" in done.out
    events, status = read_events(out)
    assert status.complete and events[0].run_id == run_id and events[0].seed == 2


def test_bad_arguments_give_one_clear_error_and_no_file(tmp_path) -> None:
    """Through the real entry point (other bad values are checked in-process in test_record)."""
    out = tmp_path / "x.mcap"
    for args, expected in (
        (["record", "experiment-99", "-o", str(out)], "experiment-09"),
        (["tutor", "reward", "+3"], "no recording is listening"),
    ):
        done = run(*args, env={"XDG_DATA_HOME": str(tmp_path / "data")})
        assert done.code == 2, (args, done.out, done.err)
        assert expected in done.err and done.err.startswith("error: "), (args, done.err)
    assert not out.exists() and not Path(str(out) + ".partial").exists()


def test_human_tutor_in_realtime_then_ctrl_c(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "human.mcap"
    partial = Path(str(out) + ".partial")
    env = {**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")}
    folder = tmp_path / "data" / "mhbp" / "tutor"

    def announced() -> list[Path]:
        return sorted(folder.glob("*.json")) if folder.is_dir() else []

    with spawn("record", "baseline", "--tutor", "human", "--realtime", "--sim-seconds", "600",
               "-q", "-o", out, "--run-id", run_id, env=env) as proc:
        proc.wait_for(announced, "tutor announce file")
        sent = run("tutor", "reward", "+5", "--note", "hand up", env=env)
        assert sent.code == 0 and f"to run {run_id}" in sent.out, sent.err
        sent = run("tutor", "penalty", "2", env=env)
        assert sent.code == 0, sent.err

        def applied() -> int:
            return sum(isinstance(e, FeedbackGiven) and e.source == "tutor" for e in _flushed(partial))

        proc.wait_for(lambda: applied() == 2, "both tutor rewards in the log")
        proc.interrupt()
        done = proc.finish()
    assert done.code == 130, done.err
    assert "(interrupted)" in done.out
    events, status = read_events(out)
    assert status.complete and isinstance(events[-1], RunEnded) and events[-1].reason == "interrupted"
    tutor = [(e.value, e.note) for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
    assert tutor == [(5.0, "hand up"), (-2.0, "")]
    assert events[-1].t_ns < 60 * 10**9, "paced to the wall clock, the run is far from its 600 s"
    assert not announced()


def test_a_killed_recorder_leaves_a_readable_partial(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "killed.mcap"
    partial = Path(str(out) + ".partial")
    with spawn("record", "baseline", "--realtime", "--sim-seconds", "600", "-q", "-o", out, "--run-id", run_id,
               env={**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")}) as proc:
        proc.wait_for(lambda: len(_flushed(partial)) > 1, "flushed chunk of events after the header")
        proc.kill()
        proc.finish()
    assert not out.exists()
    events, status = read_events(partial)
    assert not status.complete and events[0].run_id == run_id
    assert len(events) > 1 and not isinstance(events[-1], RunEnded)


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129)], ids=["SIGTERM", "SIGHUP"])
def test_sigterm_and_sighup_end_a_recording_as_cleanly_as_ctrl_c(sig, code, tmp_path, run_id, cleanup, neo4j_env) -> None:
    """What ``timeout``, ``kill`` and ``docker stop`` send, and a closed terminal: the log is complete
    and ends with run_ended; the exit status is 128 + the signal's number."""
    cleanup.append(run_id)
    out = tmp_path / "termed.mcap"
    partial = Path(str(out) + ".partial")
    with spawn("record", "baseline", "--realtime", "--sim-seconds", "600", "-q", "-o", out, "--run-id", run_id,
               env={**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")}) as proc:
        proc.wait_for(lambda: len(_flushed(partial)) > 1, "flushed chunk of events after the header")
        proc.proc.send_signal(sig)
        done = proc.finish()
    assert done.code == code, done.err
    assert "(interrupted)" in done.out and "Traceback" not in done.err
    assert out.exists() and not partial.exists()
    assert not list(tmp_path.glob("*.journal")), "the side journal goes with the partial"
    events, status = read_events(out)
    assert status.complete and isinstance(events[-1], RunEnded) and events[-1].reason == "interrupted"


@pytest.mark.slow
def test_a_full_disk_ends_the_recording_with_one_line_and_keeps_the_partial_log(tmp_path, run_id, cleanup, neo4j_env,
                                                                              neo4j_driver, neo4j_settings) -> None:
    """A real full filesystem (a 200 kB tmpfs, unmounted afterwards): exit 2, one line naming the
    partial log, no traceback; the partial log reads back as a truncated log."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    cleanup.append(run_id)
    tiny = tmp_path / "tiny"
    tiny.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", str(tiny)], check=True)
    try:
        out = tiny / "run.mcap"
        done = run("record", "baseline", "--sim-seconds", "600", "-q", "-o", out, "--run-id", run_id,
                   env={**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")})
        partial = Path(str(out) + ".partial")
        assert done.code == 2, done.err
        line = done.one_error_line()
        assert line.startswith("error: the disk is full") and str(partial) in line
        assert partial.exists() and not out.exists()
        events, status = read_events(partial)
        assert not status.complete and events[0].run_id == run_id and len(events) > 10
        stopped, kept = map(int, re.search(r"stopped at event (\d+), of which (\d+) reached the disk", line).groups())
        assert kept == len(events) <= stopped, (line, len(events))  # the message names what is readable
        applied = GraphProjector(neo4j_driver, database=neo4j_settings.database).position(run_id)
        assert applied is not None and applied < kept, "the live graph holds no event the log does not"
    finally:
        subprocess.run(["umount", str(tiny)], check=True)
