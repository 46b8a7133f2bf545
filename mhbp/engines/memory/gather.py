"""A Decision cycle's reads composed from the single queries (the in-process backend's way; the
Neo4j backend reads the same with fewer round trips, ``mhbp.engines.memory.neo4j``)."""

from __future__ import annotations

from collections.abc import Iterable
from itertools import chain

from mhbp.engines import similarity as _similarity
from mhbp.engines.memory.base import DecisionInputs, DecisionRequest, EpisodeMemory
from projections.episode_memory.records import Path


def gather(memory: EpisodeMemory, req: DecisionRequest) -> DecisionInputs:
    """Similar States (see ``similarity``), their paths, and the States and Actions on them."""
    similar = similar_states(memory, req)
    count = min(2, memory.action_count())
    if not similar:
        return DecisionInputs(action_count=count)
    paths = memory.paths(similar, req.rel_filter, req.max_hops, req.cost_per_step, req.max_paths)
    state_ids, action_ids = path_ids(paths)
    return DecisionInputs(
        similar=tuple(similar), paths=tuple(paths),
        states={s.id: s for s in memory.state_values(state_ids)},
        actions={a.id: a for a in memory.actions(action_ids)},
        action_count=count,
    )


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


def path_ids(paths: Iterable[Path]) -> tuple[list[int], list[int]]:
    """Ids of the States (after each start, and each next State) and of the Actions the paths name, ascending."""
    flat = chain.from_iterable
    states: set[int] = set()
    actions: set[int] = set()
    for p in paths:
        states.update(p.node_ids[1:])
        actions.update(flat(p.action_lists))
        if p.next_state is not None:
            states.add(p.next_state.id)
            actions.update(p.next_state.action_ids)
        if p.end_action is not None:
            actions.add(p.end_action)
    return sorted(states), sorted(actions)
