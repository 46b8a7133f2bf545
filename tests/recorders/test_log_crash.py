"""A writer killed with SIGKILL leaves a readable prefix; ``mhbp log recover`` makes it complete.

The writer runs in a real subprocess and is killed for real, either while it waits with an
open (unflushed) chunk, or while it is busy writing as fast as it can, right after it reports an
event drawn from a seeded generator. The kill follows what the child reports, never a fixed time.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from tests.cli.test_log_cli import log_cli
from mhbp.errors import LogError
from tests.factories.samples import sample_header, sample_run
from recorders.reader import open_log, read_events
from recorders.recovery import recover
from tests.harness import invoke

CHILD = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    import numpy as np
    from tests.factories.samples import sample_header, sample_run
    from recorders.writer import LogWriter

    mode, path, seconds, report_at = sys.argv[1], Path(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    writer = LogWriter(path, sample_header(seed=11), flush_seconds=1.0)
    last = 0
    for n, event in enumerate(sample_run(seconds, np.random.default_rng(11))):
        writer.write(event)
        last = event.t_ns
        if mode == "busy" and n == report_at:
            print("busy", flush=True)  # and keep writing: the parent kills us somewhere after this event
    print(last, flush=True)
    sys.stdin.read()  # wait for the kill with the chunk still open (the parent never writes; EOF if it dies)
    """
)


def _expected(seconds: float) -> list:
    return [sample_header(seed=11), *sample_run(seconds, np.random.default_rng(11))]


def _run_and_kill(tmp_path: Path, mode: str, seconds: float, report_at: int = -1) -> tuple[Path, str]:
    path = tmp_path / f"{mode}.mcap"
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    root = Path(__file__).resolve().parents[2]
    # a script's own folder heads its sys.path, so the child needs the repository root to import tests.*
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(root), os.environ.get("PYTHONPATH")]))}
    child = subprocess.Popen(
        [sys.executable, str(script), mode, str(path), str(seconds), str(report_at)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=root, env=env,
    )
    try:
        line = child.stdout.readline().strip()  # the child has written what it says
        assert line, "the writer subprocess died before writing"
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        child.stdin.close()
        child.stdout.close()
    assert child.returncode == -signal.SIGKILL
    return path, line


def test_killed_while_holding_an_open_chunk_loses_at_most_flush_seconds(tmp_path: Path) -> None:
    path, line = _run_and_kill(tmp_path, "sleep", 20.0)
    last_written = int(line)
    expected = _expected(20.0)
    events, status = read_events(path)
    kept = len(events)
    assert not status.complete
    assert 1 < kept < len(expected)
    assert events == expected[:kept]  # a prefix, exactly as written
    lost = expected[kept:]
    assert all(e.t_ns > last_written - 1_000_000_000 for e in lost)  # only the last second is lost
    assert f"truncated after event {kept - 1} at t={events[-1].t_ns / 1e9:.3f} s" in status.message
    assert status.count == kept and status.last_t_ns == events[-1].t_ns

    result = invoke("log", "info", str(path), app=log_cli())
    assert result.code == 0, result.output
    assert "truncated" in result.output and f"{kept} events kept" in result.output


def test_killed_while_busy_writing_leaves_a_readable_prefix(tmp_path: Path) -> None:
    report_at = int(np.random.default_rng(20261215).integers(500, 20_000))
    path, line = _run_and_kill(tmp_path, "busy", 100_000.0, report_at)
    assert line == "busy"
    status = open_log(path).status()
    assert not status.complete and status.count > 1
    expected = _expected(status.last_t_ns / 1e9 + 1)
    events = list(open_log(path).events())
    assert events == expected[: len(events)] and len(events) == status.count


def test_recover_rewrites_a_truncated_log_as_a_complete_one(tmp_path: Path) -> None:
    path, _ = _run_and_kill(tmp_path, "sleep", 12.0)
    truncated, before = read_events(path)
    out = tmp_path / "fixed.mcap"
    result = invoke("log", "recover", str(path), str(out), app=log_cli())
    assert result.code == 0, result.output
    assert "wrote:" in result.output and "complete" in result.output
    events, after = read_events(out)
    assert after.complete and not before.complete
    assert events == truncated and after.count == before.count
    assert open_log(out).metadata["mhbp.recovery"]["events"] == str(before.count)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["child.py", "fixed.mcap", "sleep.mcap", "sleep.mcap.journal"]  # no temp left (the killed writer's journal stays)

    again = invoke("log", "recover", str(path), str(out), app=log_cli())
    assert again.code != 0 and "exists; pass --force" in again.output
    forced = invoke("log", "recover", str(path), str(out), "--force", app=log_cli())
    assert forced.code == 0, forced.output
    same = invoke("log", "recover", str(path), str(path), "--force", app=log_cli())
    assert same.code != 0 and "would overwrite the input" in same.output
    assert read_events(path)[0] == truncated  # the input is untouched


def test_recover_leaves_no_output_when_the_input_is_unreadable(tmp_path: Path) -> None:
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + bytes(64))
    with pytest.raises(LogError):
        recover(bad, tmp_path / "out.mcap")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.mcap"]
