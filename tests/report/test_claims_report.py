"""``mhbp report`` and the README show, per experiment, the share of seeds on which its thesis claim
holds and the length (from ``data/claims.json``, or "not available" where an install has none)."""

from __future__ import annotations

from pathlib import Path

import pytest

import mhbp.report.claims as claims_module
from mhbp.report.claims import NOT_AVAILABLE, Claims, ClaimRow, SeedVerdict, shipped_claims
from mhbp.report.write import write_report
from tests.factories.report_runs import run_events, write_log
from tests.harness import invoke


def _row(experiment: str, holds: list[bool], seconds: float, length: str = "shipped") -> ClaimRow:
    return ClaimRow(experiment, length, seconds, tuple(SeedVerdict(i, h, f"evidence {i}", f"r{i}", f"x/r{i}.mcap")
                                                      for i, h in enumerate(holds)))


CLAIMS = Claims(rows=(_row("experiment-09", [True] * 9 + [False], 60.0),
                      _row("experiment-04", [True] * 10, 60.0),
                      _row("experiment-04", [True] * 7 + [False] * 3, 10800.0, "thesis")),
                seeds=tuple(range(10)), min_share=0.8, tutor="scripted", versions={})


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> list[Path]:
    folder = tmp_path_factory.mktemp("logs")
    return [write_log(folder / f"{name}.mcap", run_events(name, 3, 12)) for name in ("experiment-04", "experiment-09")]


def _table_row(markdown: str, experiment: str) -> list[str]:
    line = next(ln for ln in markdown.splitlines() if ln.startswith(f"| {experiment} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_the_report_table_has_a_seeds_column_with_each_length(logs, tmp_path: Path) -> None:
    report = write_report(logs, tmp_path / "r", claims=CLAIMS)
    text = report.markdown.read_text()
    head = next(ln for ln in text.splitlines() if ln.startswith("| experiment |"))
    assert [c.strip() for c in head.strip("|").split("|")][:3] == ["experiment", "thesis", "seeds"]
    assert _table_row(text, "experiment-09")[2] == "9/10 at 60 s"
    assert _table_row(text, "experiment-04")[2] == "10/10 at 60 s · 7/10 at 10800 s"
    nine = text.split("### experiment-09")[1].split("###")[0]
    assert "**Across seeds:** holds on 9/10 (0.90, 95% CI 0.55–1.00) at 60 s (seeds 0-9; Clopper-Pearson" in nine
    assert "on how many of seeds 0-9 the experiment's claim holds" in text
    assert report.claims is CLAIMS


def test_without_a_claims_file_the_report_says_it_is_not_available(logs, tmp_path: Path) -> None:
    text = write_report(logs, tmp_path / "r", claims=None).markdown.read_text()
    assert _table_row(text, "experiment-09")[2] == "n/a"
    assert NOT_AVAILABLE in text and "**Across seeds:**" not in text


def test_an_installed_wheel_has_no_shipped_claims(monkeypatch) -> None:
    monkeypatch.setattr(claims_module, "REPO_ROOT", None)
    assert shipped_claims() is None


def test_the_cli_prints_the_shares_next_to_the_verdicts(logs, tmp_path: Path) -> None:
    result = invoke("report", *logs, "-o", tmp_path / "r")
    assert result.code == 0, result.output
    shipped = shipped_claims()
    assert shipped is not None, "data/claims.json is shipped with the repository"
    line = next(ln for ln in result.out.splitlines() if "experiment-09" in ln and ("✔" in ln or "✘" in ln))
    assert f"· seeds: {shipped.cell('experiment-09')}" in line
