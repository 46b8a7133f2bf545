"""``mhbp render`` and ``mhbp export foxglove`` as a user meets them: progress when piped, every way
of stopping a render cleaning up alike, and faults as one line with the fix (a read-only target
folder, an unknown ``MUJOCO_GL``, a log with no simulated time, bad --quality/--workers).

Refusals that must come before the re-simulation run with Neo4j pointed at a dead port (the
harness's default), so a check that came too late would fail with a Neo4j error instead.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
from pathlib import Path

import pytest

from mhbp.paths import LOGS_DIR
from recorders.reader import open_log
from tests.faults.fault_logs import write_log
from tests.harness import console, run, spawn

pytestmark = [pytest.mark.mujoco, pytest.mark.slow]  # renders and re-simulates in child processes


def test_piped_render_prints_progress_lines(tmp_path, neo4j_env) -> None:
    """Not a terminal (the harness's pipes): one plain line per ~5 % of each step, then the result."""
    out = tmp_path / "piped.mp4"
    result = run("render", "baseline", "--to", "2", "--size", "64x48", "-o", out, env=neo4j_env)
    assert result.code == 0, result.err
    lines = result.out.splitlines()
    steps = {step: [int(m[1]) for line in lines if (m := re.match(rf"{step}: (\d+)/60 frames \(\d+%\) in ", line))]
             for step in ("re-simulating", "rendering")}
    for step, done in steps.items():
        assert len(done) >= 10 and done == sorted(done) and done[-1] == 60, (step, lines)
    assert lines[-1].startswith(f"wrote {out} (60 frames") and "" not in lines, lines
    quiet = run("render", "baseline", "--to", "2", "--size", "64x48", "-o", tmp_path / "quiet.mp4", "-q", env=neo4j_env)
    assert quiet.code == 0 and quiet.out.splitlines() == [quiet.out.strip()] and quiet.out.startswith("wrote"), quiet.out


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGHUP, 129)], ids=["SIGTERM", "SIGHUP"])
def test_a_signal_during_a_render_cleans_up_like_ctrl_c(tmp_path, neo4j_env, sig: signal.Signals, code: int) -> None:
    """``kill`` or a closed terminal while ffmpeg writes: nothing left behind, exit 128 + the signal, one line."""
    out = tmp_path / "long.mp4"
    partial = tmp_path / ".long.mp4.partial"
    with spawn("render", "experiment-10", "-o", out, "--size", "64x48", "-q", env=neo4j_env) as child:
        child.wait_for(partial.exists, "partial video")  # the encoder has started writing
        child.proc.send_signal(sig)
        result = child.finish()
    assert result.code == code, result.err
    assert result.err_lines == [f"interrupted ({sig.name}): nothing written to {out}"], result.err
    assert list(tmp_path.iterdir()) == []


def _read_only_folder(tmp_path: Path) -> tuple[Path, str, object]:
    """A folder no file can be created in: a read-only tmpfs as root, else one without write permission."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() == 0:
        subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(folder)], check=True)
        return folder, "is on a read-only file system", lambda: subprocess.run(["umount", str(folder)], check=True)
    folder.chmod(0o555)
    return folder, "no permission to write in", lambda: folder.chmod(0o755)


@pytest.mark.parametrize("command", [["render", "baseline"], ["export", "foxglove", "baseline"]], ids=["render", "export"])
def test_a_read_only_target_folder_is_one_line_with_the_fix(tmp_path, command: list[str]) -> None:
    folder, reason, undo = _read_only_folder(tmp_path)
    try:
        target = folder / "x.out"
        line = run(*command, "-o", target, "-q").one_error_line()  # before the re-simulation: Neo4j is not reached
        assert f"cannot write {target}: {folder} {reason}" in line and "choose -o in a folder you can write to" in line
        assert list(folder.iterdir()) == []
    finally:
        undo()


@pytest.mark.parametrize("command", [["render", "baseline"], ["export", "foxglove", "baseline"]], ids=["render", "export"])
def test_an_unknown_mujoco_gl_is_one_line_with_the_fix(tmp_path, command: list[str]) -> None:
    """MuJoCo reads MUJOCO_GL when it is imported: a fresh interpreter, not the warm fork server."""
    result = console(*command, "-o", tmp_path / "x.out", "-q", env={"MUJOCO_GL": "nosuch"})
    line = result.one_error_line()
    assert "MUJOCO_GL='nosuch' is not an OpenGL backend MuJoCo knows" in line
    assert "MUJOCO_GL=egl or MUJOCO_GL=osmesa" in line
    assert list(tmp_path.iterdir()) == []


def test_a_log_with_no_simulated_time_says_so(tmp_path) -> None:
    """A log that holds only its header (what a recorder killed at once leaves): no 'choose a time between 0 and 0'."""
    log = write_log(tmp_path / "header-only.mcap", open_log(LOGS_DIR / "baseline.mcap").header, [])
    for command in (["render"], ["export", "foxglove"]):
        line = run(*command, log, "-o", tmp_path / "x.out", "-q").one_error_line()
        assert f"{log} holds no simulated time (only its header)" in line and "truncated" in line, line
        assert "between 0 and 0" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["header-only.mcap"]


@pytest.mark.parametrize(("args", "needle"), [
    (["--quality", "hgh"], "--quality 'hgh' is not one of fast, high (did you mean 'high'?)"),
    (["--workers", "0"], "--workers 0 must be a whole number from 1 to 64"),
])
def test_bad_quality_or_workers_is_one_line(tmp_path, args: list[str], needle: str) -> None:
    line = run("render", "baseline", "-o", tmp_path / "x.mp4", "-q", *args).one_error_line()
    assert needle in line, line
    assert list(tmp_path.iterdir()) == []
