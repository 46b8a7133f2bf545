"""Pure logic of the time-ordered chains: where a batch of new chain nodes goes.

A chain links nodes in ``(t_ns, id)`` order. A batch of new nodes is sorted; those after the stored
tail are appended (consecutive pairs, starting from the tail), and the rare ones before it (an event
logged after a later one) are inserted one by one, in ascending order, before the appends.
"""

from __future__ import annotations

from dataclasses import dataclass

Key = tuple[int, int]
"""``(t_ns, id)`` of a chain node."""


@dataclass(frozen=True)
class ChainPlan:
    inserts: list[int]
    """Ids to insert at their place, ascending ``(t_ns, id)``; applied first, against the old tail."""
    pairs: list[list[int]]
    """``[from_id, to_id]`` relationships to append, in chain order."""
    tail: Key | None
    """The chain's last node after the batch."""


def plan_chain(tail: Key | None, keys: list[Key]) -> ChainPlan:
    """Split new chain nodes into inserts and appends relative to ``tail``."""
    ordered = sorted(keys)
    inserts = [k[1] for k in ordered if tail is not None and k < tail]
    pairs: list[list[int]] = []
    last = tail
    for key in ordered:
        if tail is not None and key < tail:
            continue
        if last is not None:
            pairs.append([last[1], key[1]])
        last = key
    return ChainPlan(inserts=inserts, pairs=pairs, tail=last)
