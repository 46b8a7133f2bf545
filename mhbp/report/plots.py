"""The PNG plots of ``mhbp report`` (matplotlib, Agg canvas, no global pyplot state)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import polars as pl
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from mhbp.report.figures import OUTCOMES, RunFigures, RunTables

PLOTS = ("rewards_pain.png", "outcomes.png", "similar_states.png", "path_values.png")
"""File names of the plots, in the order the markdown shows them."""

_OUTCOME_COLOURS = {
    "decide": "#2a9d8f",
    "brainstorm": "#e9c46a",
    "babble": "#f4a261",
    "perceive": "#8ab17d",
    "nothing": "#adb5bd",
    "drift": "#e76f51",
}
_PNG_META = {"Software": None}
"""Leave the matplotlib version out of the PNG so files are stable across installs."""


def _colours(n: int) -> list[tuple[float, float, float, float]]:
    cmap = colormaps["tab20" if n > 10 else "tab10"]
    return [cmap(i % cmap.N) for i in range(n)]


def _new(width: float = 10.0, height: float = 5.0, rows: int = 1) -> tuple[Figure, list]:
    fig = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, squeeze=False)[:, 0]
    return fig, list(axes)


def _save(fig: Figure, path: Path) -> None:
    fig.savefig(path, format="png", metadata=_PNG_META)


def _legend(ax) -> None:
    """A legend to the right of the axes, so it never hides data."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))


def _cumulative(t_ns: pl.Series, values: np.ndarray, end_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Step-plot points of a cumulative sum over simulated seconds, from 0 to the run's end."""
    t = np.asarray(t_ns.to_numpy(), dtype=float) / 1e9
    order = np.argsort(t, kind="stable")
    t, values = t[order], values[order]
    xs = np.concatenate([[0.0], t, [max(end_s, t[-1] if len(t) else 0.0)]])
    ys = np.concatenate([[0.0], np.cumsum(values), [values.sum()]])
    return xs, ys


def rewards_and_pain(runs: Sequence[RunTables], labels: Sequence[str], path: Path) -> None:
    """Cumulative reward (non-pain feedback) and cumulative pain felt over simulated time."""
    fig, (top, bottom) = _new(10, 7, rows=2)
    for run, label, colour in zip(runs, labels, _colours(len(runs))):
        end_s = run.end_ns / 1e9
        rewards = run.feedback.filter(pl.col("source") != "pain") if run.feedback.height else run.feedback
        xs, ys = _cumulative(rewards["t_ns"], rewards["value"].to_numpy().astype(float), end_s)
        top.step(xs, ys, where="post", label=label, color=colour)
        pain = run.micro.filter(pl.col("pain")) if run.micro.height else run.micro
        xs, ys = _cumulative(pain["t_ns"], np.ones(pain.height), end_s)
        bottom.step(xs, ys, where="post", label=label, color=colour)
        recorded = run.feedback.filter(pl.col("source") == "pain") if run.feedback.height else run.feedback
        if recorded.height:
            xs, ys = _cumulative(recorded["t_ns"], np.ones(recorded.height), end_s)
            bottom.step(xs, ys, where="post", color=colour, linestyle=":", linewidth=1)
    top.set_title("Rewards over time (tutor and painless-move rewards, cumulative sum)")
    top.set_ylabel("cumulative reward")
    bottom.set_title("Pain over time (solid: felt; dotted: recorded as a penalty)")
    bottom.set_ylabel("cumulative pain count")
    bottom.set_xlabel("simulated time (s)")
    _legend(top)
    _save(fig, path)


def outcome_mix(figs: Sequence[RunFigures], labels: Sequence[str], path: Path) -> None:
    """Stacked bars: share of each Decision Engine outcome per run."""
    fig, (ax,) = _new(max(6.0, 0.8 * len(figs) + 3), 5)
    x = np.arange(len(figs))
    bottom = np.zeros(len(figs))
    for outcome in OUTCOMES:
        counts = np.array([f.outcomes.get(outcome, 0) for f in figs], dtype=float)
        if not counts.any():
            continue
        shares = np.divide(counts, [max(f.cycles, 1) for f in figs]) * 100.0
        ax.bar(x, shares, bottom=bottom, label=outcome, color=_OUTCOME_COLOURS[outcome])
        bottom += shares
    ax.set_xticks(x, labels, rotation=45, ha="right")
    ax.set_ylabel("share of Decision Engine cycles (%)")
    ax.set_ylim(0, 100)
    ax.set_title("Outcome mix per experiment (number of cycles above each bar)", pad=14)
    for xi, f in zip(x, figs):
        ax.annotate(f"{f.cycles}", (xi, 100), xytext=(0, 2), textcoords="offset points", ha="center",
                    va="bottom", fontsize="x-small", annotation_clip=False)
    _legend(ax)
    _save(fig, path)


def per_cycle(runs: Sequence[RunTables], labels: Sequence[str], path: Path, *, column: str,
              title: str, ylabel: str, threshold: float | None = None, integer: bool = False) -> None:
    """Small multiples, one panel per run: a per-cycle decision column against the cycle number."""
    cols = min(3, max(1, len(runs)))
    rows = -(-len(runs) // cols)
    fig = Figure(figsize=(max(6.0, 4.2 * cols), max(4.0, 2.8 * rows + 0.8)), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.subplots(rows, cols, squeeze=False, sharex=True, sharey=True)
    for i, ax in enumerate(grid.flat):
        if i >= len(runs):
            ax.set_visible(False)
            continue
        run, colour = runs[i], f"C{i % 10}"
        dec = run.decisions.filter(pl.col(column).is_not_null()) if run.decisions.height else run.decisions
        if dec.height:
            ax.plot(dec["cycle"].to_numpy(), dec[column].to_numpy(), marker=".", markersize=4,
                    linewidth=0.8, color=colour)
        else:
            ax.text(0.5, 0.5, "no data", transform=ax.transAxes, ha="center", va="center", color="grey")
        if threshold is not None:
            ax.axhline(threshold, color="black", linestyle="--", linewidth=0.8)
        ax.set_title(labels[i], fontsize="medium")
        ax.grid(True, linewidth=0.3)
        if integer:
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    for ax in grid[-1]:
        ax.set_xlabel("Decision Engine cycle")
    for ax in grid[:, 0]:
        ax.set_ylabel(ylabel)
    note = "" if threshold is None else f" (dashed: the decision threshold pathsMaxValue, {threshold:+g})"
    fig.suptitle(title + note)
    _save(fig, path)


def write_all(runs: Sequence[RunTables], figs: Sequence[RunFigures], labels: Sequence[str], out: Path) -> list[Path]:
    """Write every plot into ``out``; return their paths in ``PLOTS`` order."""
    rewards_and_pain(runs, labels, out / PLOTS[0])
    outcome_mix(figs, labels, out / PLOTS[1])
    per_cycle(runs, labels, out / PLOTS[2], column="n_similar", title="Similar past states found per cycle",
              ylabel="similar states", integer=True)
    costs = {f.threshold for f in figs}
    per_cycle(runs, labels, out / PLOTS[3], column="best_value", title="Best path value per cycle",
              ylabel="best path value", threshold=costs.pop() if len(costs) == 1 else None)
    return [out / name for name in PLOTS]
