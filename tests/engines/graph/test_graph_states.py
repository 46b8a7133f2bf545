"""Merged states on pure data: per-channel scales learnt from the data, leader clustering."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mhbp.engines.graph.states import ChannelScales, StateClusters


def test_scales_are_the_running_std_floored() -> None:
    scales = ChannelScales(("a", "b"), floor=0.1)
    rng = np.random.default_rng(0)
    data = np.column_stack([rng.normal(0, 2.0, 500), rng.normal(5, 0.01, 500)])
    for row in data:
        scales.update(row)
    got = scales.scales()
    assert got[0] == pytest.approx(np.std(data[:, 0], ddof=1))
    assert got[1] == 0.1, "a channel that hardly varies is floored"


def test_missing_channels_are_skipped() -> None:
    scales = ChannelScales(("a", "b"), floor=0.01)
    for v in (1.0, 2.0, 3.0):
        scales.update(np.array([v, math.nan]))
    assert scales.scales()[0] == pytest.approx(1.0)
    assert scales.scales()[1] == 0.01


def test_distance_is_in_channel_scales_not_raw_units() -> None:
    """A channel in large units (pixels) and one in radians weigh alike once normalised."""
    clusters = StateClusters(("rad", "px"), radius=0.5, floor=1e-6)
    rng = np.random.default_rng(1)
    for _ in range(400):  # learn the scales: std 1 rad and std 100 px
        clusters.scales.update(np.array([rng.normal(0, 1.0), rng.normal(0, 100.0)]))
    first = clusters.assign({"rad": 0.0, "px": 0.0})
    assert clusters.assign({"rad": 0.0, "px": 30.0}) == first, "30 px is 0.3 scales: the same state"
    assert clusters.assign({"rad": 0.0, "px": 300.0}) != first, "300 px is 3 scales: another state"
    assert clusters.assign({"rad": 3.0, "px": 0.0}) not in (first,)


def test_a_reading_joins_the_nearest_cluster_and_moves_its_centre() -> None:
    clusters = StateClusters(("x",), radius=1.0, floor=1.0)  # scale 1 until the data says otherwise
    a = clusters.assign({"x": 0.0})
    b = clusters.assign({"x": 5.0})
    assert a != b and len(clusters) == 2
    assert clusters.assign({"x": 0.6}) == a
    assert clusters.centre(a)[0] == pytest.approx(0.3)
    assert clusters.nearest({"x": 4.5}) == b
    assert clusters.nearest({"x": 100.0}) is None
    assert len(clusters) == 2, "nearest() never founds a cluster"


def test_same_readings_give_same_clusters() -> None:
    rng = np.random.default_rng(7)
    rows = [{"x": float(v), "y": float(w)} for v, w in rng.normal(size=(200, 2))]
    one, two = StateClusters(("x", "y"), 0.4, 0.05), StateClusters(("x", "y"), 0.4, 0.05)
    assert [one.assign(r) for r in rows] == [two.assign(r) for r in rows]
    assert 1 < len(one) < 200
