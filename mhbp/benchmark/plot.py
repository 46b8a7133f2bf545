"""``curves.png`` of a learning benchmark: time on task per simulated minute (matplotlib, Agg canvas).

The top panel has each agent's mean over seeds with its 95% bootstrap band; below it one small
panel per agent shows every seed's own curve (thin) under the mean (thick), so a mean made of a
few perfect seeds and many failures is seen as such.
"""

from __future__ import annotations

import io
from collections.abc import Mapping

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from mhbp.benchmark.stats import AgentSummary

PNG_METADATA = {"Software": None}
"""The matplotlib version stays out of the file."""
PER_ROW = 4


def _colours(n: int) -> list[tuple[float, float, float, float]]:
    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def curves_figure(summaries: Mapping[str, AgentSummary], *, task: str, minutes: float) -> Figure:
    """The figure of ``curves.png`` (for tests and for saving)."""
    names = list(summaries)
    cols = min(PER_ROW, max(1, len(names)))
    rows = -(-len(names) // cols)
    fig = Figure(figsize=(max(10.0, 3.2 * cols + 2.5), 4.4 + 2.6 * rows), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(1 + rows, cols, height_ratios=[1.7] + [1.0] * rows)
    top = fig.add_subplot(grid[0, :])
    colours = dict(zip(names, _colours(len(names))))
    for name in names:
        s = summaries[name]
        mean, low, high = s.curve
        x = np.arange(len(mean)) + 0.5
        top.plot(x, mean, color=colours[name], linewidth=1.8, label=f"{name} (n={len(s.seeds)})")
        top.fill_between(x, low, high, color=colours[name], alpha=0.2, linewidth=0)
    top.set_xlim(0, max(1.0, float(np.ceil(minutes))))
    top.set_ylim(-0.02, 1.02)
    top.set_xlabel("simulated minute")
    top.set_ylabel("time on task")
    top.set_title(f"{task}: time on task per simulated minute\nmean over seeds and its 95% bootstrap band")
    top.grid(alpha=0.3)
    if names:
        top.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for i, name in enumerate(names):
        ax = fig.add_subplot(grid[1 + i // cols, i % cols], sharex=top)
        s = summaries[name]
        for r in s.per_seed:
            ax.plot(np.arange(len(r.curve)) + 0.5, r.curve, color=colours[name], linewidth=0.7, alpha=0.55)
        ax.plot(np.arange(len(s.curve[0])) + 0.5, s.curve[0], color="black", linewidth=1.4)
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(f"{name}: each seed (thin), mean (black)", fontsize="small")
        ax.grid(alpha=0.3)
        if i % cols == 0:
            ax.set_ylabel("time on task")
        if i // cols == rows - 1:
            ax.set_xlabel("simulated minute")
    return fig


def curves_png(summaries: Mapping[str, AgentSummary], *, task: str, minutes: float) -> bytes:
    """:func:`curves_figure` as PNG bytes (the caller writes the file)."""
    buffer = io.BytesIO()
    curves_figure(summaries, task=task, minutes=minutes).savefig(buffer, format="png", metadata=PNG_METADATA)
    return buffer.getvalue()
