"""A Decision cycle's reads composed from the single queries (the in-process backend's way;
the Neo4j backend does the same in one statement, ``mhbp/cypher/decision_cycle.cypher``)."""

from __future__ import annotations

from itertools import chain
from typing import Any

from mhbp.engines import similarity as _similarity
from mhbp.engines.memory.base import DecisionInputs, DecisionRequest


def gather(memory: Any, req: DecisionRequest) -> DecisionInputs:
    """Similar States (see ``similarity``), their paths, and the States and Actions on them."""
    inputs = DecisionInputs(similar=similar_states(memory, req), action_count=min(2, memory.action_count()))
    if not inputs.similar:
        return inputs
    inputs.paths = memory.paths(
        [{"id": s, "rank": i} for i, s in enumerate(inputs.similar)],
        req.rel_filter, req.max_hops, req.cost_per_step, req.max_paths,
    )
    state_ids, action_ids = path_ids(inputs.paths)
    inputs.state_values = {int(r["id"]): r for r in memory.state_values(state_ids)}
    inputs.actions = {int(r["id"]): r for r in memory.actions(action_ids)}
    return inputs


def similar_states(memory: Any, req: DecisionRequest) -> list[int]:
    """Past States ranked by their cluster of matching readings (see ``similarity``)."""
    if not req.current:
        return []
    found_rows = memory.similar_readings(req.current, req.threshold, req.exclude, req.limit)
    ranked = _similarity.ranked_points(found_rows["ids"], found_rows["names"], found_rows["times"], req.window_ns,
                                       req.min_names)
    found: dict[int, int] = {}
    picked: list[int] = []
    chunk = max(2 * req.max_similar, 16)
    for start in range(0, len(ranked), chunk):
        part = ranked[start:start + chunk]
        points = [{"key": start + i, "t_ns": t, "id": rid} for i, (t, rid) in enumerate(part)]
        found.update({int(r["key"]): int(r["id"]) for r in memory.states_after(points)})
        seen = start + len(part)
        picked = _similarity.pick_states([found.get(i) for i in range(seen)], req.state_id, req.max_similar)
        if len(picked) >= req.max_similar:
            break
    return picked


def path_ids(rows: list[dict[str, Any]]) -> tuple[list[int], list[int]]:
    """Ids of the States (after each start, and each next State) and of the Actions the path rows name, ascending."""
    flat = chain.from_iterable
    states = set(flat(r["node_ids"][1:] for r in rows))
    states.update(r["next_state"] for r in rows if r["next_state"] is not None)
    actions = set(flat(flat(r["action_lists"]) for r in rows))
    actions.update(flat(r["next_actions"] for r in rows))
    actions.update(r["end_action"] for r in rows if r["end_action"] is not None)
    return sorted(states), sorted(actions)
