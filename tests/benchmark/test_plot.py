"""``curves.png``: the mean-and-band panel and one per-seed panel per agent (synthetic summaries)."""

from __future__ import annotations

import numpy as np

from mhbp.benchmark.plot import curves_figure, curves_png
from mhbp.benchmark.stats import summarise
from tests.benchmark.test_stats import noisy_runs


def _summaries():
    return summarise([*noisy_runs("oracle", range(3), 0.95, 0.02), *noisy_runs("random-walk", range(3), 0.45, 0.1),
                      *noisy_runs("control", range(3), 0.3, 0.1)])


def test_one_band_per_agent_on_top_and_one_line_per_seed_below() -> None:
    summaries = _summaries()
    fig = curves_figure(summaries, task="arm-over-head", minutes=10)
    top, *panels = fig.axes
    assert [line.get_label() for line in top.get_lines()] == ["oracle (n=3)", "random-walk (n=3)", "control (n=3)"]
    assert len(top.collections) == 3  # the bands
    assert len(panels) == 3
    for ax, (name, s) in zip(panels, summaries.items()):
        assert ax.get_title().startswith(name)
        lines = ax.get_lines()
        assert len(lines) == 1 + 3  # each seed and the mean
        np.testing.assert_allclose(lines[-1].get_ydata(), s.curve[0])
    oracle_mean = top.get_lines()[0].get_ydata()
    assert np.nanmin(oracle_mean) > 0.8


def test_the_png_is_a_png_and_the_same_for_the_same_inputs() -> None:
    one = curves_png(_summaries(), task="arm-over-head", minutes=10)
    two = curves_png(_summaries(), task="arm-over-head", minutes=10)
    assert one[:8] == b"\x89PNG\r\n\x1a\n" and len(one) > 10_000
    assert one == two
