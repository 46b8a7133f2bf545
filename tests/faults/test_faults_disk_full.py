"""A full disk under the writers other than the log's (issue 22 item 11): ``project --tables``,
``report`` and ``sweep`` each end with one line, leave no temporary file, and keep what was there.

A real full filesystem: a small tmpfs, mounted for the test and unmounted after it (root only)."""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from mhbp.paths import LOGS_DIR
from tests.harness import run

pytestmark = [pytest.mark.mujoco, pytest.mark.slow]

LOG = LOGS_DIR / "experiment-11.mcap"


@pytest.fixture
def tiny(tmp_path: Path) -> Iterator[Path]:
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    folder = tmp_path / "tiny"
    folder.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], check=True)
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def _leftovers(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if p.name.endswith(".tmp") or p.name.startswith(".report-") or ".partial" in p.name]


def test_project_tables_onto_a_full_disk_is_one_line_and_leaves_no_temporary_file(tiny: Path) -> None:
    done = run("project", LOG, "--tables", tiny / "tables", "--no-neo4j", "--no-progress")
    assert done.code == 2, done.err
    line = done.one_error_line()
    assert line.startswith("error: the disk is full: cannot write") and str(tiny / "tables") in line, line
    assert _leftovers(tiny) == []


def test_report_onto_a_full_disk_is_one_line_and_keeps_the_earlier_report(tiny: Path) -> None:
    out = tiny / "report"
    out.mkdir()
    (out / "report.md").write_text("the earlier report\n")
    (tiny / "filler").write_bytes(b"\0" * 40_000)
    done = run("report", LOG, "-o", out)
    assert done.code == 2, done.err
    line = done.one_error_line()
    assert line.startswith(f"error: the disk is full: cannot write {out}"), line
    assert (out / "report.md").read_text() == "the earlier report\n"
    assert _leftovers(tiny) == []


def test_a_sweep_onto_a_full_disk_is_one_line_and_leaves_no_temporary_file(tiny: Path) -> None:
    out = tiny / "sweep"
    done = run("sweep", "experiment-11", "--seeds", "0-1", "--sim-seconds", "120", "--graph", "none", "--workers", "1",
               "-o", out, "-q")
    assert done.code == 2, done.err
    line = done.one_error_line()
    assert line.startswith("error: the disk is full: cannot write") and str(out) in line, line
    assert "Traceback" not in done.err
    assert _leftovers(tiny) == []
