"""Two recordings with the same run id on the shared Neo4j: whichever starts second is refused in
one line (the first one's lease on the run id); the lease goes with its owner (released at the
end, taken over at once when the owner was killed). Real ``mhbp record`` processes."""

from __future__ import annotations

from pathlib import Path

import pytest

from mhbp.errors import MhbpError
from recorders.events import RunEnded
from recorders.reader import read_events
from tests.harness import run, spawn

pytestmark = [pytest.mark.slow, pytest.mark.mujoco]  # child processes record a simulated body

ROLES = {
    "a": ["baseline", "--realtime", "--sim-seconds", "600", "-q"],
    "b": ["baseline", "--realtime", "--sim-seconds", "600", "-q", "--tutor", "none", "--seed", "3"],
}


def _started(partial: Path) -> bool:
    """The recording has written its first chunk (so it holds the lease and writes the graph)."""
    try:
        return len(read_events(partial)[0]) > 1
    except (MhbpError, FileNotFoundError):
        return False


@pytest.mark.parametrize("first", ["a", "b"])
def test_the_second_recording_of_a_run_id_is_refused_in_one_line(tmp_path, run_id, cleanup, neo4j_env, first) -> None:
    cleanup.append(run_id)
    second = "b" if first == "a" else "a"
    env = {**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")}
    out_first, out_second = tmp_path / f"{first}.mcap", tmp_path / f"{second}.mcap"
    with spawn("record", *ROLES[first], "-o", out_first, "--run-id", run_id, env=env) as holder:
        holder.wait_for(lambda: _started(Path(str(out_first) + ".partial")), "the first recording's first chunk")
        refused = run("record", *ROLES[second], "-o", out_second, "--run-id", run_id, env=env)
        assert holder.proc.poll() is None, "the first recording is not disturbed"
        holder.interrupt()
        done = holder.finish()
    assert refused.code == 2
    line = refused.one_error_line()
    assert line.startswith(f"error: run '{run_id}' is being recorded by process {holder.proc.pid}") and "--run-id" in line, line
    assert not out_second.exists() and not Path(str(out_second) + ".partial").exists()
    assert done.code == 130, done.err
    events, status = read_events(out_first)
    assert status.complete and isinstance(events[-1], RunEnded) and events[-1].reason == "interrupted"
    again = run("record", "baseline", "--sim-seconds", "1", "-q", "-o", out_second, "--run-id", run_id, env=env)
    assert again.code == 0, again.err  # the lease was released at the end


def test_a_killed_recorders_lease_is_taken_over(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    env = {**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")}
    with spawn("record", *ROLES["a"], "-o", tmp_path / "killed.mcap", "--run-id", run_id, env=env) as killed:
        killed.wait_for(lambda: _started(tmp_path / "killed.mcap.partial"), "the recording's first chunk")
        killed.kill()
        killed.finish()
    after = run("record", "baseline", "--sim-seconds", "1", "-q", "-o", tmp_path / "next.mcap", "--run-id", run_id, env=env)
    assert after.code == 0, after.err
    assert read_events(tmp_path / "next.mcap")[1].complete


def test_graph_drop_is_refused_while_the_run_is_recorded(tmp_path, run_id, cleanup, neo4j_env) -> None:
    """``mhbp graph drop RUN`` during RUN's live recording would leave a graph that does not match its
    log: refused in one line naming the recorder, the graph kept; after the recording it drops."""
    cleanup.append(run_id)
    env = {**neo4j_env, "XDG_DATA_HOME": str(tmp_path / "data")}
    out = tmp_path / "live.mcap"
    with spawn("record", *ROLES["a"], "-o", out, "--run-id", run_id, env=env) as recording:
        recording.wait_for(lambda: _started(Path(str(out) + ".partial")), "the recording's first chunk")
        refused = run("graph", "drop", run_id, env=env)
        stats = run("graph", "stats", run_id, env=env)
        assert recording.proc.poll() is None, "the recording is not disturbed"
        recording.interrupt()
        done = recording.finish()
    line = refused.one_error_line()
    assert line.startswith(f"error: run '{run_id}' is being recorded by process {recording.proc.pid}"), line
    assert "then drop its graph" in line
    assert stats.code == 0 and ":Run" in stats.out, stats.err  # the graph is still there
    assert done.code == 130, done.err
    dropped = run("graph", "drop", run_id, env=env)
    assert dropped.code == 0 and dropped.out.startswith("deleted "), dropped.err
