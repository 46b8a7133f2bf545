"""Across seeds: per-run measures read lazily from Parquet, and their means with bootstrap CIs.

The measures are those of ``report.csv`` (``RunFigures.row()``), computed for all runs at once by
one lazy polars query per table (``scan_parquet`` over the runs' files, only the needed columns),
so hundreds of runs cost a few column scans, not hundreds of loads. A group is an experiment
and one combination of a sweep's ``--set`` values; its mean comes with a 95% percentile
bootstrap interval from a seeded generator (the same inputs give the same interval).
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl

from mhbp.report.figures import OUTCOMES

MEASURES = (
    "cycles", *OUTCOMES, "similar_mean", "similar_max", "best_value_max", "best_value_mean",
    "rewards_count", "rewards_sum", "pain_recorded", "pain_felt",
)
"""Per-run measures, named as the columns of ``report.csv``."""

RESAMPLES = 10_000
CURVES = ("rewards_sum", "decide", "pain_felt")
"""Measures also shown over simulated time (cumulative, with bands)."""


def table_files(tables: Path, table: str, run_ids: Sequence[str]) -> list[Path]:
    return [p for p in (tables / table / f"{r}.parquet" for r in run_ids) if p.exists()]


def _scan(tables: Path, table: str, run_ids: Sequence[str], schema: dict[str, pl.DataType]) -> pl.LazyFrame:
    files = table_files(tables, table, run_ids)
    if not files:
        return pl.LazyFrame(schema=schema)
    return pl.scan_parquet(files).select(list(schema))


def run_measures(tables: Path, run_ids: Sequence[str]) -> pl.DataFrame:
    """One row per run (``run`` column, then :data:`MEASURES`), nulls where a measure does not exist."""
    runs = pl.DataFrame({"run": list(run_ids)}, schema={"run": pl.String})
    dec = _scan(tables, "decisions", run_ids, {"run": pl.String, "outcome": pl.String, "n_similar": pl.Int64, "best_value": pl.Float64})
    fb = _scan(tables, "feedback", run_ids, {"run": pl.String, "value": pl.Float64, "source": pl.String})
    micro = _scan(tables, "micro_actions", run_ids, {"run": pl.String, "pain": pl.Boolean})
    decisions = dec.group_by("run").agg(
        pl.len().cast(pl.Int64).alias("cycles"),
        *((pl.col("outcome") == o).sum().cast(pl.Int64).alias(o) for o in OUTCOMES),
        pl.col("n_similar").mean().alias("similar_mean"),
        pl.col("n_similar").max().cast(pl.Int64).alias("similar_max"),
        pl.col("best_value").max().alias("best_value_max"),
        pl.col("best_value").mean().alias("best_value_mean"),
    )
    is_pain = pl.col("source") == "pain"
    feedback = fb.group_by("run").agg(
        (~is_pain).sum().cast(pl.Int64).alias("rewards_count"),
        pl.col("value").filter(~is_pain).sum().alias("rewards_sum"),
        is_pain.sum().cast(pl.Int64).alias("pain_recorded"),
    )
    pain = micro.group_by("run").agg(pl.col("pain").sum().cast(pl.Int64).alias("pain_felt"))
    out = (
        runs.lazy()
        .join(decisions, on="run", how="left")
        .join(feedback, on="run", how="left")
        .join(pain, on="run", how="left")
        .collect()
    )
    zero = ["cycles", *OUTCOMES, "rewards_count", "pain_recorded", "pain_felt"]
    return out.with_columns(
        *(pl.col(c).fill_null(0) for c in zero), pl.col("rewards_sum").fill_null(0.0)
    ).select("run", *MEASURES)


def curve_events(tables: Path, run_ids: Sequence[str]) -> dict[str, pl.DataFrame]:
    """For each of :data:`CURVES`: ``run``, ``t_ns``, ``value`` rows whose running sum is the curve."""
    fb = _scan(tables, "feedback", run_ids, {"run": pl.String, "t_ns": pl.Int64, "value": pl.Float64, "source": pl.String})
    dec = _scan(tables, "decisions", run_ids, {"run": pl.String, "t_ns": pl.Int64, "outcome": pl.String})
    micro = _scan(tables, "micro_actions", run_ids, {"run": pl.String, "t_ns": pl.Int64, "pain": pl.Boolean})
    frames = pl.collect_all([
        fb.filter(pl.col("source") != "pain").select("run", "t_ns", "value"),
        dec.filter(pl.col("outcome") == "decide").select("run", "t_ns", pl.lit(1.0).alias("value")),
        micro.filter(pl.col("pain")).select("run", "t_ns", pl.lit(1.0).alias("value")),
    ])
    return dict(zip(CURVES, frames))


def stream(seed: int, *labels: str) -> np.random.Generator:
    """A generator for one (group, measure): independent of which other groups are reported."""
    key = int.from_bytes(hashlib.sha256("\x1f".join(labels).encode()).digest()[:8], "big")
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(key,)))


@dataclass(frozen=True)
class Estimate:
    n: int
    mean: float | None
    low: float | None
    high: float | None


def bootstrap_mean(values: np.ndarray, rng: np.random.Generator, resamples: int = RESAMPLES, level: float = 0.95) -> Estimate:
    """Mean of ``values`` (NaN left out) with a percentile bootstrap interval."""
    x = np.asarray(values, dtype=float)
    x = x[~np.isnan(x)]
    if len(x) == 0:
        return Estimate(0, None, None, None)
    mean = float(x.mean())
    if len(x) == 1:
        return Estimate(1, mean, mean, mean)
    means = x[rng.integers(0, len(x), size=(resamples, len(x)))].mean(axis=1)
    tail = (1.0 - level) / 2 * 100
    low, high = np.percentile(means, [tail, 100 - tail])
    return Estimate(len(x), mean, float(low), float(high))


def bootstrap_curve(matrix: np.ndarray, rng: np.random.Generator, resamples: int = RESAMPLES, level: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over rows (runs) of ``matrix`` per column (time), and the bootstrap band."""
    mean = matrix.mean(axis=0)
    if matrix.shape[0] < 2:
        return mean, mean.copy(), mean.copy()
    idx = rng.integers(0, matrix.shape[0], size=(resamples, matrix.shape[0]))
    means = matrix[idx].mean(axis=1)
    tail = (1.0 - level) / 2 * 100
    low, high = np.percentile(means, [tail, 100 - tail], axis=0)
    return mean, low, high


def cumulative_on_grid(events: pl.DataFrame, run_ids: Sequence[str], grid_ns: np.ndarray) -> np.ndarray:
    """Runs × grid: the running sum of each run's ``value`` at each grid time (events at t <= grid)."""
    out = np.zeros((len(run_ids), len(grid_ns)))
    if events.height == 0:
        return out
    parts = events.sort("run", "t_ns", maintain_order=True).partition_by("run", as_dict=True)
    for row, run in enumerate(run_ids):
        part = parts.get((run,))
        if part is None:
            continue
        t = part["t_ns"].to_numpy()
        sums = np.concatenate([[0.0], np.cumsum(part["value"].to_numpy())])
        out[row] = sums[np.searchsorted(t, grid_ns, side="right")]
    return out
