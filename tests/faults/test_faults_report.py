"""``mhbp report DIR`` (a sweep folder) leaves out a log listed as done that is truncated or
unreadable, and names it, instead of counting it as a run with 0 cycles and 0 rewards."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.harness import invoke

pytestmark = pytest.mark.mujoco


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report") / "sweep"
    done = invoke("sweep", "experiment-09", "--seeds", "0-2", "--sim-seconds", "6", "--graph", "none", "--workers", "1",
                  "-o", str(out), "-q")
    assert done.code == 0, done.output
    return out


def _logs(folder: Path) -> list[Path]:
    doc = json.loads((folder / "sweep.json").read_text())
    return [folder / t["log"] for t in doc["tasks"]]


def test_a_truncated_and_a_foreign_log_are_left_out_and_named(sweep: Path) -> None:
    first = invoke("report", str(sweep))
    assert first.code == 0 and "sweep report on 3 run(s)" in first.output, first.output
    truncated, garbage, kept = _logs(sweep)
    data = truncated.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    garbage.write_bytes(b"not an mcap log at all")
    result = invoke("report", str(sweep))
    assert result.code == 0, result.output
    assert "sweep report on 1 run(s)" in result.output
    warnings = [line for line in result.output.splitlines() if line.startswith("warning: left out")]
    assert len(warnings) == 2 and str(truncated) in warnings[0] and str(garbage) in warnings[1], warnings
    assert "truncated" in warnings[0]
    markdown = (sweep / "report" / "sweep.md").read_text()
    assert "Logs left out, incomplete or unreadable (2):" in markdown and truncated.name in markdown
    runs = (sweep / "report" / "runs.csv").read_text()
    assert kept.stem in runs and truncated.stem not in runs and garbage.stem not in runs
