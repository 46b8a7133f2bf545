"""Perception readings of one run, per name, sorted by value for range lookups.

Each name keeps a *main* part (numpy arrays sorted by value, searched with ``searchsorted``) and a
small unsorted *tail* that new readings are appended to; the tail is merged into the main part
once it holds an eighth of it (at least :data:`MIN_TAIL`), so appending stays O(1) amortised
and a lookup scans at most a bounded tail.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from projections.episode_memory.records import SearchRange, SimilarReadings

MIN_TAIL = 512
"""Readings a tail may hold before it is merged, whatever the main part's size."""


@dataclass
class _Part:
    values: np.ndarray = field(default_factory=lambda: np.empty(0, np.float64))
    times: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    ids: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))


class _NameReadings:
    """The readings of one perception name: sorted main part plus unsorted tail buffers."""

    def __init__(self) -> None:
        self.main = _Part()
        self.tail_values = np.empty(MIN_TAIL, np.float64)
        self.tail_times = np.empty(MIN_TAIL, np.int64)
        self.tail_ids = np.empty(MIN_TAIL, np.int64)
        self.tail = 0

    def __len__(self) -> int:
        return len(self.main.values) + self.tail

    def add(self, value: float, t_ns: int, reading_id: int) -> None:
        if self.tail == len(self.tail_values):
            if self.tail >= max(MIN_TAIL, len(self.main.values) // 8):
                self._merge()
            else:
                self._grow()
        i = self.tail
        self.tail_values[i] = value
        self.tail_times[i] = t_ns
        self.tail_ids[i] = reading_id
        self.tail = i + 1

    def _grow(self) -> None:
        size = 2 * len(self.tail_values)
        for name in ("tail_values", "tail_times", "tail_ids"):
            old = getattr(self, name)
            new = np.empty(size, old.dtype)
            new[: self.tail] = old[: self.tail]
            setattr(self, name, new)

    def _merge(self) -> None:
        n = self.tail
        order = np.argsort(self.tail_values[:n], kind="stable")
        values = self.tail_values[:n][order]
        at = np.searchsorted(self.main.values, values, side="right")
        self.main = _Part(
            np.insert(self.main.values, at, values),
            np.insert(self.main.times, at, self.tail_times[:n][order]),
            np.insert(self.main.ids, at, self.tail_ids[:n][order]),
        )
        self.tail = 0

    def matching(self, value: float, lo: float, hi: float, threshold: float) -> tuple[np.ndarray, np.ndarray]:
        """``(times, ids)`` of readings with ``lo <= v <= hi`` and ``|v - value| <= threshold``."""
        main = self.main
        a = int(np.searchsorted(main.values, lo, side="left"))
        b = int(np.searchsorted(main.values, hi, side="right"))
        v = main.values[a:b]
        keep = np.abs(v - value) <= threshold
        times, ids = main.times[a:b][keep], main.ids[a:b][keep]
        if self.tail:
            tv = self.tail_values[: self.tail]
            tk = (tv >= lo) & (tv <= hi) & (np.abs(tv - value) <= threshold)
            if tk.any():
                times = np.concatenate([times, self.tail_times[: self.tail][tk]])
                ids = np.concatenate([ids, self.tail_ids[: self.tail][tk]])
        return times, ids


class ReadingIndex:
    """All perception readings of a run, looked up by name and value range."""

    def __init__(self) -> None:
        self._by_name: dict[str, _NameReadings] = {}

    def add(self, name: str, value: float, t_ns: int, reading_id: int) -> None:
        store = self._by_name.get(name)
        if store is None:
            store = self._by_name[name] = _NameReadings()
        store.add(value, t_ns, reading_id)

    @property
    def names(self) -> int:
        """Number of distinct perception names."""
        return len(self._by_name)

    def __len__(self) -> int:
        return sum(len(s) for s in self._by_name.values())

    def similar(self, ranges: Sequence[SearchRange], threshold: float, exclude: Sequence[int],
                limit: int) -> SimilarReadings:
        """The ``decision_similar_readings`` answer: matching readings of the ranges' names,
        without ``exclude``, newest first in ``(t_ns, id)`` order, at most ``limit``."""
        times_parts: list[np.ndarray] = []
        ids_parts: list[np.ndarray] = []
        name_of: list[str] = []
        counts: list[int] = []
        for search in ranges:
            name = search.name
            store = self._by_name.get(name)
            if store is None:
                continue
            t, i = store.matching(search.value, search.lo, search.hi, float(threshold))
            if len(t):
                times_parts.append(t)
                ids_parts.append(i)
                name_of.append(name)
                counts.append(len(t))
        if not times_parts or limit <= 0:
            return SimilarReadings()
        times = np.concatenate(times_parts)
        ids = np.concatenate(ids_parts)
        which = np.repeat(np.arange(len(counts)), counts)
        excluded = set(int(x) for x in exclude)
        want = limit + len(excluded)
        if len(times) > want:
            # only readings at or after the want-th newest time can be among the answer
            cut = np.partition(times, len(times) - want)[len(times) - want]
            near = times >= cut
            times, ids, which = times[near], ids[near], which[near]
        order = np.lexsort((-ids, -times))
        if excluded:
            order = order[~np.isin(ids[order], np.fromiter(excluded, np.int64, len(excluded)))]
        order = order[:limit]
        labels = np.array(name_of, dtype=object)
        return SimilarReadings(tuple(ids[order].tolist()), tuple(labels[which[order]].tolist()),
                               tuple(times[order].tolist()))
