"""Bootstrap intervals and cumulative curves of ``mhbp report DIR`` (pure logic, small arrays)."""

from __future__ import annotations

import numpy as np
import polars as pl

from mhbp.report import aggregate as agg


def test_bootstrap_mean_is_seeded_and_brackets_the_mean() -> None:
    x = np.array([1.0, 2.0, 3.0, 4.0, 10.0])
    a = agg.bootstrap_mean(x, agg.stream(0, "g", "m"), resamples=2000)
    b = agg.bootstrap_mean(x, agg.stream(0, "g", "m"), resamples=2000)
    c = agg.bootstrap_mean(x, agg.stream(1, "g", "m"), resamples=2000)
    assert a == b and a != c
    assert a.n == 5 and a.mean == 4.0
    assert 1.0 <= a.low < 4.0 < a.high <= 10.0


def test_bootstrap_mean_leaves_out_missing_values_and_handles_one_run() -> None:
    e = agg.bootstrap_mean(np.array([np.nan, 2.0, np.nan]), agg.stream(0, "x"))
    assert (e.n, e.mean, e.low, e.high) == (1, 2.0, 2.0, 2.0)
    assert agg.bootstrap_mean(np.array([np.nan]), agg.stream(0, "x")).mean is None


def test_cumulative_on_grid_counts_events_up_to_each_time() -> None:
    events = pl.DataFrame({"run": ["b", "a", "a", "b"], "t_ns": [5, 1, 3, 2], "value": [1.0, 2.0, 0.5, 4.0]})
    grid = np.array([0, 1, 2, 3, 6])
    out = agg.cumulative_on_grid(events, ["a", "b", "c"], grid)
    assert out.tolist() == [[0, 2, 2, 2.5, 2.5], [0, 0, 4, 4, 5], [0, 0, 0, 0, 0]]
    mean, low, high = agg.bootstrap_curve(out, agg.stream(0, "c"), resamples=500)
    assert np.allclose(mean, out.mean(axis=0))
    assert np.all(low <= mean + 1e-12) and np.all(mean <= high + 1e-12)
