"""Pure logic of ``decision_paths``: the forward paths of the State/Reward chain, walked in Python.

The chain is linear in time (every State and Reward in ``(t_ns, id)`` order), so the bounded,
acyclic forward paths from a start State are its prefixes: from the start, every Reward within
``max_hops`` steps ends one path. Both episode-memory backends read, for each start, the chain
as an ordered list from that start (the in-process memory slices its own list, the Neo4j memory
reads it along the time indexes) and hand it here, so both value and order the paths alike.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import msgspec

from projections.episode_memory.records import ChainNode, NextState, Path, Reward, State


class Segment(msgspec.Struct, frozen=True):
    """The chain from one start State: ``nodes[0]`` is the start, then the chain in order."""

    rank: int
    nodes: Sequence[ChainNode]
    """At least the first ``max_hops + 1`` nodes from the start (fewer only where the chain ends);
    more may follow (the Neo4j memory reads further States to find each path's next State)."""


def next_state_in(nodes: Sequence[ChainNode], after: int, created: Callable[[int], int | None]) -> NextState | None:
    """The first State of ``nodes`` after position ``after``, or None; ``created(action_id)`` gives
    the creation time of each of its macro-actions (None for one the memory does not hold)."""
    for node in nodes[after + 1:]:
        if type(node) is State:
            return NextState(node.id, node.action_ids, tuple(created(a) for a in node.action_ids))
    return None


def chain_paths(segments: Sequence[Segment], max_hops: int, cost_per_step: float, max_paths: int,
                next_state: Callable[[Segment, int], NextState | None]) -> list[Path]:
    """Paths from every segment's start to each Reward within ``max_hops`` steps, the best
    ``max_paths`` by (value desc, start rank, steps, node ids); ``next_state(segment, position)``
    gives the first State after the node at ``position`` (the path's final Reward)."""
    found = []
    walked: list[tuple[tuple[int, ...], tuple[tuple[int, ...], ...], tuple[float, ...]]] = []
    for seg_index, seg in enumerate(segments):
        nodes = seg.nodes[: max_hops + 1]
        ids = tuple(n.id for n in nodes)
        values: list[float] = []
        total = 0.0
        for steps in range(1, len(nodes)):
            node = nodes[steps]
            if type(node) is Reward:
                values.append(node.value)
                total = total + node.value  # left to right, as a sum along the path
                # sorted as is: value desc, rank, steps, node ids (never equal past them)
                found.append((-(total - steps * cost_per_step), seg.rank, steps, ids[: steps + 1], seg_index, len(values)))
        lists = tuple(n.action_ids if type(n) is State else () for n in nodes[1:]) if values else ()
        walked.append((ids, lists, tuple(values)))
    found.sort()
    paths = []
    after: dict[int, NextState | None] = {}  # paths from several starts often end at the same Reward
    for negative, rank, steps, node_ids, seg_index, count in found[:max_paths]:
        seg = segments[seg_index]
        _, lists, values = walked[seg_index]
        end = seg.nodes[steps]
        if end.id not in after:
            after[end.id] = next_state(seg, steps)
        paths.append(Path(
            start=node_ids[0], rank=rank, steps=steps, value=-negative, rewards=values[:count], node_ids=node_ids,
            action_lists=lists[:steps], end_t=end.t_ns, end_action=end.action_id, next_state=after[end.id],
        ))
    return paths
