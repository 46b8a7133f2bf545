"""The per-run node id counter shared by every node kind (see ``recorders.events``)."""

from __future__ import annotations


class IdCounter:
    """Hands out node ids 1, 2, 3, … in creation order; deterministic by construction."""

    def __init__(self, start: int = 1) -> None:
        self._next = start

    def next(self) -> int:
        value = self._next
        self._next += 1
        return value

    @property
    def peek(self) -> int:
        """The id the next call to :meth:`next` returns."""
        return self._next
