"""External input of a run (a human tutor's messages), and the one rule for taking it back from a log.

The agent loop polls an :class:`InputSource` once per step at simulation time. While recording it
is the tutor's socket (:class:`mhbp.run.tutor.TutorServer`); when a log is replayed or re-recorded
it is a :class:`LogInputSource` built by :func:`inputs_from_log`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol

from mhbp.run.tutor_protocol import TutorRejected, TutorReward
from recorders.events import FeedbackGiven, InputRejected, RunStarted

TutorInput = TutorReward | TutorRejected

__all__ = ["InputSource", "LogInputSource", "TutorInput", "inputs_from_log"]


class InputSource(Protocol):
    """External input for the agent loop, polled once per loop step at simulation time ``now_ns``."""

    def poll(self, now_ns: int) -> list[TutorInput]: ...


def inputs_from_log(events: Iterable[object]) -> list[tuple[int, TutorInput]]:
    """The external input a recording applied, as ``(t_ns, item)`` in log order (``events`` header first).

    The rule: every ``InputRejected`` was external input (only a message from outside can be
    refused); a ``FeedbackGiven`` with ``source == "tutor"`` was external only when the header's
    ``tutor.kind`` is ``human`` — with a scripted tutor the same events come from the seeded script,
    which a replay computes again. Intrinsic, pain and painless rewards are never external."""
    items: list[tuple[int, TutorInput]] = []
    human = False
    for event in events:
        if isinstance(event, RunStarted):
            human = event.config.get("tutor", {}).get("kind") == "human"
        elif isinstance(event, FeedbackGiven) and event.source == "tutor" and human:
            items.append((event.t_ns, TutorReward(event.value, event.note)))
        elif isinstance(event, InputRejected):
            items.append((event.t_ns, TutorRejected(event.reason, event.size, event.count)))
    return items


class LogInputSource:
    """External input taken back from a log: yields each item once its ``t_ns`` is reached.

    ``items`` are ``(t_ns, TutorReward | TutorRejected)`` in log order, as :func:`inputs_from_log` gives."""

    def __init__(self, items: Iterable[tuple[int, TutorInput]]) -> None:
        self._items = list(items)
        self._next = 0

    @classmethod
    def from_log(cls, events: Iterable[object]) -> LogInputSource:
        """The external input of a log's events (header first), by :func:`inputs_from_log`'s rule."""
        return cls(inputs_from_log(events))

    def poll(self, now_ns: int) -> list[TutorInput]:
        out: list[TutorInput] = []
        while self._next < len(self._items) and self._items[self._next][0] <= now_ns:
            out.append(self._items[self._next][1])
            self._next += 1
        return out
