"""``mhbp record`` and ``mhbp tutor`` as a user runs them: real processes, signals and sockets."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from recorders.events import FeedbackGiven, RunEnded
from recorders.reader import read_events

pytestmark = pytest.mark.mujoco  # child processes record a simulated body

MHBP = [str(Path(sys.executable).with_name("mhbp"))]


def _env(tmp_path: Path, neo4j_env: dict[str, str] | None = None) -> dict[str, str]:
    """A child's environment: its own data folder (tutor file), and the test server when given."""
    return {**os.environ, **(neo4j_env or {}), "XDG_DATA_HOME": str(tmp_path / "data"), "_TYPER_FORCE_DISABLE_TERMINAL": "1"}


def _wait_for(path: Path, proc: subprocess.Popen, what: str, limit: float = 60.0) -> None:
    """Wait until ``path`` exists (a synchronisation, not a timing check)."""
    deadline = time.monotonic() + limit
    while not path.exists():
        if proc.poll() is not None:
            pytest.fail(f"the recorder exited ({proc.returncode}) before {what}: {proc.stderr.read() if proc.stderr else ''}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"no {what} after {limit} s")
        time.sleep(0.1)



def test_record_writes_a_log_and_a_summary(tmp_path, run_id, cleanup, neo4j_settings, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "x.mcap"
    done = subprocess.run([*MHBP, "record", "baseline", "--sim-seconds", "3", "--seed", "2", "-q", "-o", str(out), "--run-id", run_id],
                          env=_env(tmp_path, neo4j_env), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"run      {run_id}" in done.stdout and "events" in done.stdout and "real-time factor" in done.stdout
    events, status = read_events(out)
    assert status.complete and events[0].run_id == run_id and events[0].seed == 2


def test_bad_arguments_give_one_clear_error_and_no_file(tmp_path) -> None:
    """Through the real entry point (other bad values are checked in-process in test_record)."""
    out = tmp_path / "x.mcap"
    for args, expected in (
        (["record", "experiment-99", "-o", str(out)], "experiment-09"),
        (["tutor", "reward", "+3"], "no recording is listening"),
    ):
        done = subprocess.run([*MHBP, *args], env=_env(tmp_path), capture_output=True, text=True, timeout=60)
        assert done.returncode == 2, (args, done.stdout, done.stderr)
        assert expected in done.stderr and done.stderr.startswith("error: "), (args, done.stderr)
    assert not out.exists() and not Path(str(out) + ".partial").exists()


def test_human_tutor_in_realtime_then_ctrl_c(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "human.mcap"
    env = _env(tmp_path, neo4j_env)
    proc = subprocess.Popen([*MHBP, "record", "baseline", "--tutor", "human", "--realtime", "--sim-seconds", "600",
                             "-q", "-o", str(out), "--run-id", run_id],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        announce = tmp_path / "data" / "mhbp" / "tutor" / "current.json"
        _wait_for(announce, proc, "tutor announce file")
        sent = subprocess.run([*MHBP, "tutor", "reward", "+5", "--note", "hand up"], env=env, capture_output=True, text=True, timeout=30)
        assert sent.returncode == 0 and f"to run {run_id}" in sent.stdout, sent.stderr
        sent = subprocess.run([*MHBP, "tutor", "penalty", "2"], env=env, capture_output=True, text=True, timeout=30)
        assert sent.returncode == 0, sent.stderr
        time.sleep(1.0)  # let the realtime loop reach its next step and apply both
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    assert "(interrupted)" in stdout
    events, status = read_events(out)
    assert status.complete and isinstance(events[-1], RunEnded) and events[-1].reason == "interrupted"
    tutor = [(e.value, e.note) for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
    assert tutor == [(5.0, "hand up"), (-2.0, "")]
    assert events[-1].t_ns < 60 * 10**9, "paced to the wall clock, the run is far from its 600 s"
    assert not announce.exists()


def test_a_killed_recorder_leaves_a_readable_partial(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "killed.mcap"
    partial = Path(str(out) + ".partial")
    proc = subprocess.Popen([*MHBP, "record", "baseline", "--realtime", "--sim-seconds", "600", "-q", "-o", str(out), "--run-id", run_id],
                            env=_env(tmp_path, neo4j_env), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(partial, proc, "partial log")
        time.sleep(3.0)  # a few simulated seconds, so some chunks are on disk
        proc.kill()
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert not out.exists()
    events, status = read_events(partial)
    assert not status.complete and events[0].run_id == run_id
    assert len(events) > 1 and not isinstance(events[-1], RunEnded)
