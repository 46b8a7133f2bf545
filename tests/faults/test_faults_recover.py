"""``mhbp log recover`` on a full disk (issue 22 item 11): ``ENOSPC`` at any one of its writes, its
fsync or its rename (injected in ``recorders.files``, where it does all its writing) gives one
``error:`` line and a non-zero exit, leaves no temporary file behind (no ``.OUT.*.partial``, no
journal of it) and an earlier OUT, replaced with ``--force``, exactly as it was."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from recorders.reader import open_log
from recorders.writer import LogWriter, journal_path
from tests.factories.samples import sample_header, sample_run
from tests.harness import invoke
from tests.recorders.io_faults import Faults


@pytest.fixture()
def killed(tmp_path: Path) -> Path:
    """A truncated log with its journal, in a folder of its own."""
    folder = tmp_path / "in"
    folder.mkdir()
    events = list(sample_run(12.0, np.random.default_rng(2)))
    live, log = folder / "live.mcap", folder / "killed.mcap"
    writer = LogWriter(live, sample_header(run_id="recover-full", seed=2), flush_seconds=1.0, chunk_size=2048)
    for n, event in enumerate(events):
        writer.write(event)
        writer.sync()
        if n >= len(events) // 2 and not log.exists() and journal_path(live).stat().st_size > 0:
            shutil.copy(live, log)
            shutil.copy(journal_path(live), journal_path(log))
    writer.close()
    live.unlink()
    status = open_log(log).status()
    assert not status.complete and "more events from the journal" in status.message
    return log


def test_a_full_disk_at_any_write_fsync_or_rename_of_recover(killed: Path, tmp_path: Path, monkeypatch) -> None:
    out = tmp_path / "out"
    out.mkdir()
    earlier = out / "earlier.mcap"
    earlier.write_bytes(b"an earlier output")
    inputs = {p: p.read_bytes() for p in killed.parent.iterdir()}
    faults = Faults(monkeypatch)
    faults.arm(None)
    probe = invoke("log", "recover", killed, out / "probe.mcap")
    assert probe.code == 0, probe.output
    calls = list(faults.calls)
    (out / "probe.mcap").unlink()
    assert calls.count("write") >= 3 and "fsync" in calls and calls[-1] == "replace"
    assert "create" in calls and "rewind" not in calls, "the rewrite keeps no journal of its own"
    for at in range(len(calls)):
        for target, extra in ((out / "new.mcap", ()), (earlier, ("--force",))):
            faults.arm(at)
            result = invoke("log", "recover", killed, target, *extra)
            faults.arm(None)
            line = result.one_error_line()
            assert result.exception is None, (at, result.exception)
            assert f"{target}: cannot write the recovered log (No space left on device); no output was written" in line
            assert ("is unchanged" in line) == (target == earlier), line
            assert "free some space" in line
            assert sorted(p.name for p in out.iterdir()) == ["earlier.mcap"], (at, calls[at], "a temporary file was left")
            assert earlier.read_bytes() == b"an earlier output"
    assert {p: p.read_bytes() for p in killed.parent.iterdir()} == inputs, "the input log and its journal are untouched"
