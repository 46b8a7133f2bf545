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


def next_state_in(nodes: Sequence[ChainNode], after: int) -> NextState | None:
    """The first State of ``nodes`` after position ``after``, or None."""
    for node in nodes[after + 1:]:
        if isinstance(node, State):
            return NextState(node.id, node.action_ids)
    return None


def chain_paths(segments: Sequence[Segment], max_hops: int, cost_per_step: float, max_paths: int,
                next_state: Callable[[Segment, int], NextState | None]) -> list[Path]:
    """Paths from every segment's start to each Reward within ``max_hops`` steps, the best
    ``max_paths`` by (value desc, start rank, steps, node ids); ``next_state(segment, position)``
    gives the first State after the node at ``position`` (the path's final Reward)."""
    found = []
    for seg_index, seg in enumerate(segments):
        nodes = seg.nodes
        ids = None
        total = 0.0
        for steps in range(1, min(max_hops, len(nodes) - 1) + 1):
            node = nodes[steps]
            if type(node) is Reward:
                if ids is None:
                    ids = tuple(n.id for n in nodes[: max_hops + 1])
                total = total + node.value  # left to right, as a sum along the path
                found.append((total - steps * cost_per_step, seg.rank, steps, ids[: steps + 1], seg_index))
    found.sort(key=lambda f: (-f[0], f[1], f[2], f[3]))
    paths = []
    lists: dict[int, tuple[tuple[int, ...], ...]] = {}
    after: dict[int, NextState | None] = {}  # paths from several starts often end at the same Reward
    for value, rank, steps, node_ids, seg_index in found[:max_paths]:
        seg = segments[seg_index]
        nodes = seg.nodes
        if seg_index not in lists:
            lists[seg_index] = tuple(n.action_ids if type(n) is State else ()
                                     for n in nodes[1: min(max_hops, len(nodes) - 1) + 1])
        end = nodes[steps]
        assert isinstance(end, Reward)
        if end.id not in after:
            after[end.id] = next_state(seg, steps)
        paths.append(Path(
            start=nodes[0].id, rank=rank, steps=steps, value=value,
            rewards=tuple(n.value for n in nodes[1: steps + 1] if type(n) is Reward),
            node_ids=node_ids, action_lists=lists[seg_index][:steps], end_t=end.t_ns, end_action=end.action_id,
            next_state=after[end.id],
        ))
    return paths
