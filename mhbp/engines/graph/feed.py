"""What the graph engine reads from the episode memory, in one place.

Two reads, both through the :class:`~mhbp.engines.memory.base.EpisodeMemory` contract (so
``--memory inproc`` and ``--memory neo4j`` give the same log): the newest perception readings
(``current_perceptions``) and the chain's States and Rewards since a point (``chain_after``).
Each call returns only what is new since the previous one, oldest first, as typed records; the
memory's rows end here and nothing else in the engine sees them.
"""

from __future__ import annotations

from collections.abc import Iterator
from mhbp.engines.memory import ChainNode, EpisodeMemory, Reading

CHAIN_PAGE = 1000
"""Chain rows read per memory call."""


class MemoryFeed:
    """Reads what is new in the episode memory since the previous call."""

    def __init__(self, memory: EpisodeMemory, window: int) -> None:
        self.memory = memory
        self.window = window
        """How many of the newest readings one call may see (``decision.state_perceptions``)."""
        self._seen: tuple[int, int] = (-1, -1)
        self._chain_at: tuple[int, int] = (-1, -1)

    def readings(self) -> list[Reading]:
        """The readings logged since the previous call, oldest first."""
        rows = self.memory.current_perceptions(self.window)
        fresh = [r for r in rows if (r.t_ns, r.id) > self._seen]
        fresh.reverse()
        if fresh:
            self._seen = (fresh[-1].t_ns, fresh[-1].id)
        return fresh

    def chain(self) -> Iterator[ChainNode]:
        """The chain's States and Rewards since the previous call, in ``(t_ns, id)`` order."""
        while True:
            rows = self.memory.chain_after(self._chain_at[0], self._chain_at[1], CHAIN_PAGE)
            for node in rows:
                self._chain_at = (node.t_ns, node.id)
                yield node
            if len(rows) < CHAIN_PAGE:
                return
