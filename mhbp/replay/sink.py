"""The event sink replay puts in place of the log writer: each event is checked against the log as it is made."""

from __future__ import annotations

import dataclasses
from typing import Any

from mhbp.replay.compare import Difference, first_difference
from recorders.events import Event


class Diverged(Exception):
    """Raised by :class:`CheckingSink` inside the agent loop at the first event that differs."""

    def __init__(self, difference: Difference) -> None:
        super().__init__(difference.describe())
        self.difference = difference


class CheckingSink:
    """Stands in for the log writer: numbers each event like the writer does and compares it with
    the logged event of that index at once, so a divergence stops the replay where it happens.

    Events past the end of ``expected`` are counted but not compared (a truncated log)."""

    def __init__(self, expected: list[Event]) -> None:
        self.expected = expected
        self.count = 1  # the header (index 0) is written by the writer's constructor
        self.events: list[Event] = []
        """Every replayed event after the header that has a logged counterpart."""

    def write(self, event: Event) -> int:
        index = self.count
        self.count += 1
        if index < len(self.expected):
            check(index, self.expected[index], event)
            self.events.append(event)
        return index


def check(index: int, logged: Event, replayed: Event) -> None:
    """Raise :class:`Diverged` when ``replayed`` is not exactly the ``logged`` event ``index``."""
    if logged == replayed:
        return
    diff = first_difference([logged], [replayed])
    if diff is not None:
        raise Diverged(dataclasses.replace(diff, index=index))
