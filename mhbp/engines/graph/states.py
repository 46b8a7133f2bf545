"""Merged states: readings → clusters under a normalised distance (thesis ch. 5, "assign a
group/cluster id to states").

Each channel (perception name) has a scale learned from the data (:class:`ChannelScales`, the
running standard deviation of the values seen, never below a floor), so radians, metres and
pixels are compared in the same units. A reading vector joins the nearest cluster whose centre is
within ``radius`` in the normalised Chebyshev distance (largest per-channel difference over that
channel's scale), else it founds a new cluster; a centre is the running mean of its members.
Pure logic: no body, no memory, no randomness.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np


class ChannelScales:
    """Running mean and standard deviation per channel (Welford), floored at ``floor``."""

    def __init__(self, channels: Sequence[str], floor: float) -> None:
        self.channels = tuple(channels)
        self.floor = float(floor)
        self._n = np.zeros(len(self.channels))
        self._mean = np.zeros(len(self.channels))
        self._m2 = np.zeros(len(self.channels))

    def update(self, vector: np.ndarray) -> None:
        """Add one reading vector (NaN = channel not perceived yet, skipped)."""
        seen = ~np.isnan(vector)
        self._n[seen] += 1
        delta = vector[seen] - self._mean[seen]
        self._mean[seen] += delta / self._n[seen]
        self._m2[seen] += delta * (vector[seen] - self._mean[seen])

    def scales(self) -> np.ndarray:
        """Per-channel scale: the standard deviation so far, at least ``floor``."""
        var = np.divide(self._m2, np.maximum(self._n - 1, 1))
        return np.maximum(np.sqrt(var), self.floor)


class StateClusters:
    """Leader clustering of reading vectors under the normalised Chebyshev distance."""

    def __init__(self, channels: Sequence[str], radius: float, floor: float) -> None:
        if not channels:
            raise ValueError("merged states need at least one channel")
        self.channels = tuple(channels)
        self.radius = float(radius)
        self.scales = ChannelScales(self.channels, floor)
        self._sums = np.zeros((0, len(self.channels)))
        self._counts = np.zeros((0, len(self.channels)))

    def __len__(self) -> int:
        return len(self._sums)

    def vector(self, values: Mapping[str, float]) -> np.ndarray:
        """The channels' values as a vector (NaN where a channel has no value)."""
        return np.array([float(values[c]) if c in values else math.nan for c in self.channels])

    def centre(self, cluster: int) -> np.ndarray:
        """Mean of the cluster's members per channel (NaN where none had the channel)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self._sums[cluster] / self._counts[cluster]

    def distances(self, vector: np.ndarray) -> np.ndarray:
        """Normalised Chebyshev distance of ``vector`` to every cluster centre (channels missing on
        either side are left out)."""
        if not len(self):
            return np.zeros(0)
        with np.errstate(invalid="ignore", divide="ignore"):
            centres = self._sums / self._counts
        diff = np.abs(centres - vector) / self.scales.scales()
        diff = np.where(np.isnan(diff), 0.0, diff)
        return diff.max(axis=1)

    def nearest(self, values: Mapping[str, float]) -> int | None:
        """The cluster ``values`` would join (without joining it), or None."""
        d = self.distances(self.vector(values))
        if not len(d):
            return None
        best = int(np.argmin(d))  # the first of equals: the oldest cluster
        return best if d[best] <= self.radius else None

    def assign(self, values: Mapping[str, float]) -> int:
        """The cluster of ``values``: the nearest within ``radius`` (its centre moves), else a new one."""
        vector = self.vector(values)
        self.scales.update(vector)
        d = self.distances(vector)
        seen = ~np.isnan(vector)
        if len(d) and d.min() <= self.radius:
            cluster = int(np.argmin(d))
        else:
            cluster = len(self._sums)
            self._sums = np.vstack([self._sums, np.zeros(len(self.channels))])
            self._counts = np.vstack([self._counts, np.zeros(len(self.channels))])
        self._sums[cluster, seen] += vector[seen]
        self._counts[cluster, seen] += 1
        return cluster
