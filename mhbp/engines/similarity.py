"""Pure logic of ``getCurrentState`` and ``getSimilarStates`` (thesis fig. 48, experiment 8).

The graph queries fetch rows; everything here is deterministic list work on those rows, so it
can be unit-tested without a database.

Similarity, as this project defines it from the thesis's description:

1. Every perception name of the current State is compared with the past readings of the same
   name: a reading matches when ``|past - current| <= similarity_threshold``.
2. The matching readings are grouped in time: a cluster starts at its oldest reading and takes
   every following reading within ``cluster_window_seconds`` of that start.
3. Clusters are ranked by size (most populated first), then by the number of distinct names they
   matched, then newest first (ties broken by the newest reading's id: a total order).
4. A cluster must have matched at least ``max_perception_name_count`` distinct perception names.
5. Each surviving cluster points at the State that followed its newest reading (the State that
   reading was part of); duplicates and the current State are dropped, at most
   ``max_similar_states`` are kept.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from projections.episode_memory.records import Reading, SearchRange


@dataclass(frozen=True)
class Cluster:
    """Matching readings that lie within one time window."""

    readings: tuple[Reading, ...]
    """Oldest first."""

    @property
    def size(self) -> int:
        return len(self.readings)

    @property
    def names(self) -> frozenset[str]:
        return frozenset(r.name for r in self.readings)

    @property
    def last(self) -> Reading:
        return self.readings[-1]


def current_state(readings: Sequence[Reading]) -> tuple[tuple[int, ...], dict[str, float]]:
    """``(perception_ids, values)`` from the newest readings (newest first).

    ``perception_ids`` keeps every reading's id in the given order; ``values`` holds the newest
    reading of each name, keyed in name order.
    """
    newest: dict[str, float] = {}
    for reading in readings:
        if reading.name not in newest:
            newest[reading.name] = reading.value
    return tuple(r.id for r in readings), {name: newest[name] for name in sorted(newest)}


def newest_ids(readings: Sequence[Reading]) -> tuple[int, ...]:
    """Ids of the readings that give the current values (the newest row of each name).

    These are left out of the similarity search; older readings, even those that are also among
    the current State's ``perception_ids``, remain comparable past experience."""
    seen: set[str] = set()
    ids: list[int] = []
    for reading in readings:
        if reading.name not in seen:
            seen.add(reading.name)
            ids.append(reading.id)
    return tuple(ids)


def search_ranges(values: Mapping[str, float], threshold: float) -> tuple[SearchRange, ...]:
    """One :class:`SearchRange` per name: ``[lo, hi]`` is ``value ± threshold`` widened by a hair
    so the index seek never drops a reading the exact ``abs()`` test would accept."""
    ranges = []
    for name in sorted(values):
        value = values[name]
        slack = 1e-9 * (1.0 + abs(value) + threshold)
        ranges.append(SearchRange(name, value, value - threshold - slack, value + threshold + slack))
    return tuple(ranges)


def clusters(readings: Iterable[Reading], window_ns: int) -> list[Cluster]:
    """Group readings in time order; a cluster spans at most ``window_ns`` from its first reading."""
    ordered = sorted(readings, key=lambda r: (r.t_ns, r.id))
    out: list[Cluster] = []
    current: list[Reading] = []
    for reading in ordered:
        if current and reading.t_ns - current[0].t_ns > window_ns:
            out.append(Cluster(tuple(current)))
            current = []
        current.append(reading)
    if current:
        out.append(Cluster(tuple(current)))
    return out


def rank_clusters(found: Iterable[Cluster], min_names: int) -> list[Cluster]:
    """Clusters with at least ``min_names`` distinct names, best first (a total order)."""
    kept = [c for c in found if len(c.names) >= min_names]
    return sorted(kept, key=lambda c: (-c.size, -len(c.names), -c.last.t_ns, -c.last.id))


def ranked_points(ids: Sequence[int], names: Sequence[str], times: Sequence[int], window_ns: int,
                  min_names: int) -> list[tuple[int, int]]:
    """``(t_ns, id)`` of the newest reading of every ranked cluster, best first: the same as
    ``[(c.last.t_ns, c.last.id) for c in rank_clusters(clusters(readings, window_ns), min_names)]``
    on the parallel lists of ``decision_similar_readings`` (newest first), without an object per
    reading (a cycle may cluster thousands)."""
    ts, rids, rnames = list(times)[::-1], list(ids)[::-1], list(names)[::-1]  # oldest first
    found = []
    i, n = 0, len(ts)
    while i < n:
        j = bisect.bisect_right(ts, ts[i] + window_ns, i)  # the window from the cluster's first reading
        size = j - i
        distinct = 1 if size == 1 else len(set(rnames[i:j]))
        if distinct >= min_names:
            found.append((-size, -distinct, -ts[j - 1], -rids[j - 1]))
        i = j
    found.sort()
    return [(-f[2], -f[3]) for f in found]


def pick_states(states: Iterable[int | None], exclude: int, limit: int) -> list[int]:
    """The State ids of ranked clusters (None = no State followed), in rank order, without
    duplicates or ``exclude``, at most ``limit``."""
    picked: list[int] = []
    for state in states:
        if len(picked) >= limit:
            break
        if state is None or state == exclude or state in picked:
            continue
        picked.append(state)
    return picked


def differs_too_much(expected: Mapping[str, float], current: Mapping[str, float], limit: float) -> bool:
    """``differTooMuch``: any perception both states share differs by more than ``limit``."""
    return any(abs(current[name] - value) > limit for name, value in expected.items() if name in current)
