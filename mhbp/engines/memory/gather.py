"""A Decision cycle's reads composed from the single queries (the in-process backend's way; the
Neo4j backend reads the same with fewer round trips, ``mhbp.engines.memory.neo4j``)."""

from __future__ import annotations

from mhbp.engines import similarity as _similarity
from mhbp.engines.memory.base import DecisionInputs, DecisionRequest, EpisodeMemory


def gather(memory: EpisodeMemory, req: DecisionRequest) -> DecisionInputs:
    """Similar States (see ``similarity``) and their paths."""
    similar = similar_states(memory, req)
    count = min(2, memory.action_count())
    if not similar:
        return DecisionInputs(action_count=count)
    paths = memory.paths(similar, req.rel_filter, req.max_hops, req.cost_per_step, req.max_paths)
    return DecisionInputs(similar=tuple(similar), paths=tuple(paths), action_count=count)


def similar_states(memory: EpisodeMemory, req: DecisionRequest) -> list[int]:
    """Past States ranked by their cluster of matching readings (see ``similarity``)."""
    if not req.current:
        return []
    found = memory.similar_readings(req.current, req.threshold, req.exclude, req.limit)
    ranked = _similarity.ranked_points(found.ids, found.names, found.times, req.window_ns, req.min_names)
    return pick_ranked(ranked, req, memory.states_after)


def pick_ranked(ranked: list[tuple[int, int]], req: DecisionRequest, states_after) -> list[int]:
    """The States after the ranked points, picked in rank order (see ``similarity.pick_states``),
    asked for a chunk of points at a time until ``max_similar`` are found."""
    found: list[int | None] = []
    picked: list[int] = []
    chunk = max(2 * req.max_similar, 16)
    for start in range(0, len(ranked), chunk):
        found.extend(states_after(ranked[start:start + chunk]))
        picked = _similarity.pick_states(found, req.state_id, req.max_similar)
        if len(picked) >= req.max_similar:
            break
    return picked
