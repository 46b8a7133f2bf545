"""The benchmark's statistics on synthetic per-episode scores (pure logic, no body, no log)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mhbp.benchmark import stats
from mhbp.benchmark.stats import seed_result, summarise
from mhbp.benchmark.table import summary_markdown
from mhbp.tasks.measure import EpisodeScore

EPISODE_NS = 20_000_000_000


def episodes(held: list[int], checks: int = 20) -> list[EpisodeScore]:
    """Consecutive 20 s episodes holding ``held[i]`` of their checks (the first held check comes first)."""
    return [
        EpisodeScore(i, i * EPISODE_NS, checks, h, None if h == 0 else float(checks - h + 1))
        for i, h in enumerate(held)
    ]


def noisy_runs(agent: str, seeds: range, level: float, spread: float, n_episodes: int = 30) -> list[stats.SeedResult]:
    """Per seed, episodes whose time on task scatters around ``level`` (a generator per seed)."""
    out = []
    for seed in seeds:
        rng = np.random.default_rng(1000 + seed)
        seed_level = float(np.clip(level + rng.normal(0, spread), 0, 1))
        held = [int(h) for h in rng.binomial(20, seed_level, size=n_episodes)]
        out.append(seed_result(agent, seed, episodes(held), minutes=n_episodes // 3, episode_seconds=20.0))
    return out


def test_minute_curve_pools_the_checks_of_the_episodes_that_started_in_each_minute() -> None:
    curve = stats.minute_curve(episodes([20, 10, 0, 5, 5, 5]), minutes=3)
    assert curve[0] == pytest.approx(30 / 60)
    assert curve[1] == pytest.approx(15 / 60)
    assert math.isnan(curve[2])  # no episode started in the third minute
    assert stats.area(curve) == pytest.approx((0.5 + 0.25) / 2)


def test_final_is_the_mean_of_the_last_15_episodes_or_of_all_of_a_short_run() -> None:
    held = [0] * 10 + [20] * 15
    assert stats.final_time_on_task(episodes(held)) == pytest.approx(1.0)
    assert stats.final_time_on_task(episodes([0, 20, 10])) == pytest.approx(0.5)
    assert math.isnan(stats.final_time_on_task([]))


def test_episodes_to_80_is_the_first_full_window_of_5_reaching_it() -> None:
    held = [0, 0, 20, 20, 20, 20]  # 1-5: 0.6, 2-6: 0.8
    assert stats.episodes_to(episodes(held)) == 6
    assert stats.episodes_to(episodes([20] * 5)) == 5  # the earliest possible
    assert stats.episodes_to(episodes([20] * 4)) is None  # no full window
    assert stats.episodes_to(episodes([15] * 40)) is None  # 0.75 never reaches 0.8


def test_first_success_counts_from_the_run_start_and_reset_to_success_penalises_misses() -> None:
    scores = episodes([0, 0, 18])  # episode 3 first holds 3 s after its reset, at 40 + 3 s
    assert stats.first_success(scores) == pytest.approx(43.0)
    assert stats.first_success(episodes([0, 0])) is None
    assert stats.reset_to_success(scores, 20.0) == pytest.approx((20 + 20 + 3) / 3)


def test_seed_result_of_a_perfect_run() -> None:
    r = seed_result("oracle", 0, episodes([20] * 9), minutes=3, episode_seconds=20.0)
    assert r.auc == 1.0 and r.final == 1.0 and r.episodes == 9 and r.episodes_to_80 == 5
    assert r.first_success_s == pytest.approx(1.0)
    assert list(r.curve) == [1.0, 1.0, 1.0]


def test_intervals_contain_the_mean_and_narrow_with_more_seeds() -> None:
    few = summarise(noisy_runs("a", range(5), 0.6, 0.15))["a"]
    many = summarise(noisy_runs("a", range(40), 0.6, 0.15))["a"]
    for s in (few, many):
        for e in (s.auc, s.final):
            assert e.low < e.mean < e.high
        mean, low, high = s.curve
        assert np.all(low <= mean + 1e-12) and np.all(mean <= high + 1e-12)
    assert (many.auc.high - many.auc.low) < (few.auc.high - few.auc.low)
    assert (many.final.high - many.final.low) < (few.final.high - few.final.low)
    assert few.auc.n == 5 and many.auc.n == 40


def test_paired_difference_of_identical_agents_is_exactly_zero() -> None:
    control = noisy_runs("control", range(8), 0.5, 0.2)
    same = [stats.SeedResult(**{**r.__dict__, "agent": "copy"}) for r in control]
    out = summarise([*control, *same])
    diff = out["copy"].vs_control["auc"]
    assert (diff.mean, diff.low, diff.high) == (0.0, 0.0, 0.0)
    assert out["copy"].vs_control["final"].mean == 0.0
    assert out["control"].vs_control["auc"].mean == 0.0


def test_paired_difference_pairs_by_seed_and_sees_a_consistent_gain() -> None:
    """A gain of +0.2 on every seed over a control that varies a lot between seeds: pairing removes the
    between-seed spread, so the interval is tight around +0.2 although the two agents' own intervals overlap."""
    control = noisy_runs("control", range(10), 0.4, 0.25)
    better = []
    for seed in range(10):
        rng = np.random.default_rng(1000 + seed)
        seed_level = float(np.clip(0.4 + rng.normal(0, 0.25), 0, 1))
        held = [int(h) for h in rng.binomial(20, seed_level, size=30)]
        up = [min(20, h + 4) for h in held]
        better.append(seed_result("better", seed, episodes(up), minutes=10, episode_seconds=20.0))
    out = summarise([*control, *better])
    diff = out["better"].vs_control["auc"]
    assert 0.0 < diff.low <= diff.mean <= diff.high < 0.21
    assert diff.n == 10
    own = out["better"].auc, out["control"].auc
    assert own[0].low < own[1].high, "the unpaired intervals overlap"


def test_no_control_no_difference_and_missing_seeds_are_left_out() -> None:
    out = summarise(noisy_runs("a", range(3), 0.5, 0.1))
    assert out["a"].vs_control is None
    control = noisy_runs("control", range(2), 0.5, 0.1)
    out = summarise([*noisy_runs("a", range(3), 0.5, 0.1), *control])
    assert out["a"].vs_control["auc"].n == 2  # seed 2 has no control run to pair with


def test_the_same_inputs_give_the_same_intervals_and_other_agents_do_not_change_them() -> None:
    runs = noisy_runs("a", range(6), 0.5, 0.2)
    first = summarise(runs)["a"]
    again = summarise(runs)["a"]
    with_other = summarise([*noisy_runs("b", range(6), 0.9, 0.05), *runs])["a"]
    for s in (again, with_other):
        assert (s.auc.low, s.auc.high, s.final.low, s.final.high) == (first.auc.low, first.auc.high, first.final.low, first.final.high)
    reseeded = summarise(runs, seed=1)["a"]
    assert (reseeded.auc.low, reseeded.auc.high) != (first.auc.low, first.auc.high)


def test_seeds_at_85_and_the_median_episodes_to_80() -> None:
    runs = [
        seed_result("a", 0, episodes([20] * 15), minutes=5, episode_seconds=20.0),
        seed_result("a", 1, episodes([17] * 15), minutes=5, episode_seconds=20.0),  # 0.85 counts
        seed_result("a", 2, episodes([10] * 15), minutes=5, episode_seconds=20.0),
    ]
    s = summarise(runs)["a"]
    assert s.seeds_final_at_least_085 == 2
    assert s.episodes_to_80 == [5, 5, None]
    assert s.episodes_to_80_median == 5
    runs[1] = seed_result("a", 1, episodes([10] * 15), minutes=5, episode_seconds=20.0)
    assert summarise(runs)["a"].episodes_to_80_median is None  # most seeds never reached it


def test_summary_json_has_the_documented_keys() -> None:
    out = summarise([*noisy_runs("control", range(3), 0.5, 0.1), *noisy_runs("graph", range(3), 0.7, 0.1)])
    doc = stats.summary_json(out, task="arm-over-head", minutes=10)
    entry = doc["agents"]["graph"]
    for key in ("auc", "auc_ci", "final", "final_ci", "seeds_final_at_least_085", "episodes_to_80", "first_success_s"):
        assert key in entry
    assert entry["auc_ci"][0] <= entry["auc"] <= entry["auc_ci"][1]
    assert len(entry["vs_control"]["auc_diff_ci"]) == 2
    assert doc["task"] == "arm-over-head" and doc["definitions"]["final_episodes"] == 15
    assert len(entry["curve"]["mean"]) == 10


def test_every_agent_is_paired_with_every_other() -> None:
    """``vs`` holds each other agent: a − b is −(b − a) seed by seed, the higher-seed counts add up to the
    seeds where the two differ, and a consistent gain over a non-control agent has an interval above 0."""
    low = noisy_runs("low", range(8), 0.3, 0.2)
    high = []
    for r in low:
        curve = np.clip(r.curve + 0.3, 0, 1)
        high.append(stats.SeedResult(**{**r.__dict__, "agent": "high", "curve": curve, "auc": float(curve.mean()),
                                        "final": min(1.0, r.final + 0.3)}))
    mid = noisy_runs("mid", range(5), 0.5, 0.2)  # fewer seeds: pairs over the 5 both ran
    out = summarise([*low, *high, *mid])
    assert set(out["high"].vs) == {"low", "mid"} and set(out["low"].vs) == {"high", "mid"}
    up, down = out["high"].vs["low"], out["low"].vs["high"]
    assert up.auc.mean == pytest.approx(-down.auc.mean) and up.auc.low > 0 and down.auc.high < 0
    assert (up.auc_higher, down.auc_higher) == (8, 0) and up.auc.n == 8
    assert out["mid"].vs["low"].auc.n == 5
    assert out["high"].vs_control is None  # no control ran
    doc = stats.summary_json(out, task="reach")
    entry = doc["agents"]["high"]["vs"]["low"]
    assert entry["auc_higher_seeds"] == 8 and entry["seeds"] == 8 and entry["auc_diff_ci"][0] > 0
    assert "high" not in doc["agents"]["high"]["vs"] and "vs_control" not in doc["agents"]["high"]


def test_summary_markdown_shows_the_paired_differences() -> None:
    out = summarise([*noisy_runs("control", range(4), 0.2, 0.05), *noisy_runs("graph", range(4), 0.9, 0.05)])

    class Plan:  # the fields summary_markdown reads
        task, tier, tier_overridden, seeds, minutes, agents = "reach", "smoke", True, (0, 1, 2, 3), 10.0, ("control", "graph")

    text = summary_markdown(Plan(), out)
    assert "## Paired differences by seed" in text and "### AUC" in text and "### final" in text
    row = next(line for line in text.splitlines() if line.startswith("| graph | ") and "**" in line)
    assert "4/4" in row  # graph above control on every seed, in bold


def test_a_seed_twice_is_refused() -> None:
    runs = noisy_runs("a", range(2), 0.5, 0.1)
    with pytest.raises(ValueError, match="seed 0 twice"):
        summarise([*runs, runs[0]])
