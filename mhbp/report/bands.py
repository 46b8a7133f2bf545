"""The PNG plots of ``mhbp report DIR``: group means with their 95% bootstrap bands (matplotlib, Agg)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from mhbp.report.plots import _colours, _legend, _new, _save

PANELS = (
    ("cycles", "Decision Engine cycles"),
    ("decide", "cycles that decided (replayed a path)"),
    ("similar_mean", "similar past states per cycle (mean)"),
    ("best_value_max", "best path value (max)"),
    ("rewards_sum", "sum of rewards"),
    ("pain_felt", "pain felt (clipped moves)"),
)
CURVE_TITLES = {
    "rewards_sum": "cumulative reward (tutor and painless moves)",
    "decide": "cumulative decisions taken",
    "pain_felt": "cumulative pain felt",
}


def measures_plot(groups: Sequence[Any], path: Path) -> None:
    """One panel per key measure: each group's mean with its 95% CI as an error bar."""
    rows = (len(PANELS) + 1) // 2
    fig = Figure(figsize=(12.0, 1.2 + rows * (0.9 + 0.35 * len(groups))), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 2, squeeze=False).ravel()
    colours = _colours(len(groups))
    ys = np.arange(len(groups))
    for ax, (measure, title) in zip(axes, PANELS):
        for y, group, colour in zip(ys, groups, colours):
            e = group.estimates[measure]
            if e.mean is None:
                continue
            ax.errorbar([e.mean], [y], xerr=[[e.mean - e.low], [e.high - e.mean]], fmt="o", color=colour, capsize=4)
        ax.set_yticks(ys, [f"{g.label} · n={len(g.run_ids)}" for g in groups], fontsize="small")
        ax.invert_yaxis()
        ax.set_title(title, fontsize="medium")
        ax.grid(axis="x", alpha=0.3)
    fig.suptitle("Means across seeds with 95% bootstrap intervals")
    _save(fig, path)


def curves_plot(groups: Sequence[Any], grid_s: np.ndarray, path: Path) -> None:
    """Cumulative curves over simulated time: the mean of the group's runs and its 95% band."""
    fig, axes = _new(10.0, 3.2 * len(CURVE_TITLES), rows=len(CURVE_TITLES))
    colours = _colours(len(groups))
    for ax, (name, title) in zip(axes, CURVE_TITLES.items()):
        for group, colour in zip(groups, colours):
            mean, low, high = group.curves[name]
            ax.plot(grid_s, mean, color=colour, label=f"{group.label} (n={len(group.run_ids)})")
            ax.fill_between(grid_s, low, high, color=colour, alpha=0.2, linewidth=0)
        ax.set_title(title)
        ax.set_xlabel("simulated seconds")
        ax.grid(alpha=0.3)
        _legend(ax)
    _save(fig, path)
