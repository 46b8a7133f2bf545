"""The share of seeds and its exact interval (mhbp/report/claims_stats.py), and the claims files
(mhbp/report/claims.py) computed from synthetic verdicts: pure, no recording."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from mhbp.errors import LogError
from mhbp.report.claims import (
    Claims,
    ClaimRow,
    SeedVerdict,
    from_json,
    load_claims,
    outputs,
    seeds_text,
    share_cell,
    to_json,
)
from mhbp.report.claims_stats import METHOD, _binom_cdf, clopper_pearson, share_of

# Clopper–Pearson 95% bounds for n = 10 (the beta quantiles; e.g. R's binom.test(8, 10)$conf.int)
KNOWN = {
    0: (0.0, 0.3084971),
    1: (0.0025286, 0.4450161),
    5: (0.1870860, 0.8129140),
    8: (0.4439045, 0.9747893),
    9: (0.5549839, 0.9974714),
    10: (0.6915029, 1.0),
}


@pytest.mark.parametrize("held", sorted(KNOWN))
def test_clopper_pearson_matches_the_beta_quantiles_at_ten_seeds(held: int) -> None:
    low, high = clopper_pearson(held, 10)
    assert low == pytest.approx(KNOWN[held][0], abs=1e-6) and high == pytest.approx(KNOWN[held][1], abs=1e-6)


def test_the_bounds_are_where_the_binomial_tails_are_two_and_a_half_percent() -> None:
    for n in (3, 10, 25):
        for held in range(1, n):
            low, high = clopper_pearson(held, n)
            assert 1.0 - _binom_cdf(held - 1, n, low) == pytest.approx(0.025, abs=1e-9)
            assert _binom_cdf(held, n, high) == pytest.approx(0.025, abs=1e-9)
            assert low < held / n < high


def test_the_interval_is_symmetric_and_shrinks_with_more_seeds() -> None:
    low, high = clopper_pearson(3, 10)
    low2, high2 = clopper_pearson(7, 10)
    assert low == pytest.approx(1 - high2, abs=1e-12) and high == pytest.approx(1 - low2, abs=1e-12)
    assert (lambda a, b: b - a)(*clopper_pearson(80, 100)) < (lambda a, b: b - a)(*clopper_pearson(8, 10))


@pytest.mark.parametrize("held,n", [(-1, 10), (11, 10), (1, 0), (True, 10)])
def test_impossible_counts_are_refused(held: int, n: int) -> None:
    with pytest.raises(ValueError):
        clopper_pearson(held, n)


def test_the_share_of_a_set_of_verdicts() -> None:
    share = share_of([True] * 7 + [False] * 3)
    assert (share.held, share.n, share.share) == (7, 10, 0.7)
    assert (share.low, share.high) == clopper_pearson(7, 10)
    assert share.text() == "7/10 (0.70, 95% CI 0.35–0.93)"
    with pytest.raises(ValueError):
        share_of([])


def _row(experiment: str, holds: list[bool], seconds: float = 60.0, length: str = "shipped") -> ClaimRow:
    return ClaimRow(experiment=experiment, length=length, sim_seconds=seconds, verdicts=tuple(
        SeedVerdict(seed=i, holds=h, evidence=f"evidence {i}", run_id=f"{experiment}-s{i}", log=f"{experiment}/s{i}.mcap")
        for i, h in enumerate(holds)))


def _claims() -> Claims:
    rows = (_row("experiment-09", [True] * 9 + [False]),
            _row("experiment-11", [True, False, False, True, False, True, True, False, True, False], 600.0),
            _row("experiment-11", [True] * 10, 10800.0, "thesis"))
    return Claims(rows=rows, seeds=tuple(range(10)), min_share=0.8, tutor="scripted", versions={"mhbp": "test"})


def test_claims_json_gives_share_interval_failing_seeds_and_length(tmp_path: Path) -> None:
    doc = to_json(_claims())
    assert doc["interval"] == METHOD and doc["seeds"] == list(range(10)) and doc["min_share"] == 0.8
    nine, eleven, thesis = doc["experiments"]
    assert (nine["held"], nine["seeds"], nine["share"], nine["failing_seeds"], nine["below_min_share"]) == (9, 10, 0.9, [9], False)
    assert nine["interval"] == [round(v, 4) for v in clopper_pearson(9, 10)]
    assert (eleven["sim_seconds"], eleven["held"], eleven["failing_seeds"], eleven["below_min_share"]) == (600.0, 5, [1, 2, 4, 7, 9], True)
    assert (thesis["length"], thesis["sim_seconds"], thesis["held"], thesis["interval"][1]) == ("thesis", 10800.0, 10, 1.0)
    assert [r["evidence"] for r in eleven["runs"] if not r["holds"]] == ["evidence 1", "evidence 2", "evidence 4", "evidence 7", "evidence 9"]
    path = tmp_path / "claims.json"
    path.write_bytes(outputs(_claims())["claims.json"])
    assert load_claims(path) == _claims()  # round trip
    assert [r.experiment for r in load_claims(path).below()] == ["experiment-11"]


def test_claims_md_lists_every_failing_seed_with_its_evidence() -> None:
    md = outputs(_claims())["claims.md"].decode()
    assert "| experiment-09 | 60 s | ✔ 9/10 | 0.90 | 0.55–1.00 |" in md
    assert "| experiment-11 | 600 s | ✘ 5/10 | 0.50 | 0.19–0.81 |" in md
    assert "| experiment-11 | 10800 s (thesis) | ✔ 10/10 | 1.00 | 0.69–1.00 |" in md
    assert "### experiment-11, 600 s" in md and "- seed 7: evidence 7 (`experiment-11/s7.mcap`)" in md
    assert "10800 s (thesis)\n" not in md.split("## Failing seeds")[1]  # no section for a row without failures
    assert METHOD in md


def test_the_same_verdicts_give_the_same_bytes() -> None:
    assert outputs(_claims()) == outputs(_claims())


def test_the_report_cell_names_each_length() -> None:
    claims = _claims()
    assert share_cell(claims.for_experiment("experiment-11")) == "5/10 at 600 s · 10/10 at 10800 s"
    assert share_cell(claims.for_experiment("experiment-01")) == "–"
    assert seeds_text([0, 1, 2, 3, 5, 7, 8]) == "0-3,5,7-8"


@pytest.mark.parametrize("text,words", [
    ("[]", "not an mhbp-claims/1 document"),
    ('{"format": "mhbp-claims/1"}', "malformed (KeyError"),
    ("{", "unreadable"),
])
def test_a_bad_claims_file_is_one_error_naming_it(tmp_path: Path, text: str, words: str) -> None:
    path = tmp_path / "claims.json"
    path.write_text(text)
    with pytest.raises(LogError, match=words.replace("(", r"\(")) as err:
        load_claims(path)
    assert str(path) in str(err.value)
    with pytest.raises(LogError, match="no claims.json at"):
        load_claims(tmp_path / "none.json")


def test_a_row_without_runs_is_refused() -> None:
    doc = to_json(_claims())
    doc["experiments"][0]["runs"] = []
    with pytest.raises(LogError, match="experiment-09 at 60 s has no runs"):
        from_json(json.loads(json.dumps(doc)), Path("claims.json"))
    assert math.isclose(share_of([True]).low, 0.025)


def test_merging_claims_keeps_every_row_and_names_a_rows_own_seeds() -> None:
    from mhbp.report.claims import merge

    ten = Claims(rows=(_row("experiment-11", [True] * 10, 600.0),), seeds=tuple(range(10)), min_share=0.8,
                 tutor="scripted", versions={"mhbp": "test"})
    two = Claims(rows=(ClaimRow("experiment-11", "thesis", 10800.0, (
        SeedVerdict(1, True, "e1", "r1", "a/r1.mcap"), SeedVerdict(5, False, "e5", "r5", "a/r5.mcap"))),),
        seeds=(1, 5), min_share=0.8, tutor="scripted", versions={"mhbp": "test"})
    both = merge([ten, two])
    assert [r.sim_seconds for r in both.rows] == [600.0, 10800.0] and both.seeds == tuple(range(10))
    assert both.cell("experiment-11") == "10/10 at 600 s · 1/2 at 10800 s (seeds 1,5)"
    assert "| experiment-11 | 10800 s (thesis) | ✘ 1/2 (seeds 1,5) |" in outputs(both)["claims.md"].decode()
    with pytest.raises(LogError, match="experiment-11 at 600 s is in two of the claims files"):
        merge([ten, ten])
    with pytest.raises(LogError, match="other versions"):
        merge([ten, Claims(two.rows, two.seeds, 0.8, "scripted", {"mhbp": "other"})])
