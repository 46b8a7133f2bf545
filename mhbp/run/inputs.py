"""External input of a run (a human tutor's messages, the actions of an agent outside mHBP), and
the one rule for taking it back from a log.

The agent loop polls an :class:`InputSource` once per step at simulation time. While recording it
is the tutor's socket (:class:`mhbp.run.tutor.TutorServer`); when a log is replayed or re-recorded
it is a :class:`LogInputSource` built by :func:`inputs_from_log`. The actions of an outside agent
(a Gymnasium step, :mod:`mhbp.gym`) reach a recording through the session's step API
(:meth:`mhbp.run.session.Session.act`), and a replay through this module, as :class:`ExternalAction`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

from mhbp.run.tutor_protocol import TutorRejected, TutorReward
from recorders.events import ActionChosen, FeedbackGiven, InputRejected, RunStarted


@dataclass(frozen=True)
class ExternalAction:
    """The action an outside agent chose for the tick of engine ``engine`` at ``t_ns`` (an ``ActionChosen``
    taken back from a log: only that tick may take it)."""

    engine: str
    action: int
    t_ns: int


TutorInput = TutorReward | TutorRejected
ExternalInput = TutorReward | TutorRejected | ExternalAction

__all__ = ["ExternalAction", "ExternalInput", "InputSource", "LogInputSource", "TutorInput", "inputs_from_log"]


class InputSource(Protocol):
    """External input for the agent loop, polled once per loop step at simulation time ``now_ns``."""

    def poll(self, now_ns: int) -> list[ExternalInput]: ...


def inputs_from_log(events: Iterable[object]) -> list[tuple[int, ExternalInput]]:
    """The external input a recording applied, as ``(t_ns, item)`` in log order (``events`` header first).

    The rule: every ``InputRejected`` was external input (only a message from outside can be
    refused); a ``FeedbackGiven`` with ``source == "tutor"`` was external only when the header's
    ``tutor.kind`` is ``human`` — with a scripted tutor the same events come from the seeded script,
    which a replay computes again. Intrinsic, pain and painless rewards are never external. Every
    ``ActionChosen`` was external (an outside agent's action)."""
    items: list[tuple[int, ExternalInput]] = []
    human = False
    for event in events:
        if isinstance(event, RunStarted):
            human = event.config.get("tutor", {}).get("kind") == "human"
        elif isinstance(event, FeedbackGiven) and event.source == "tutor" and human:
            items.append((event.t_ns, TutorReward(event.value, event.note)))
        elif isinstance(event, InputRejected):
            items.append((event.t_ns, TutorRejected(event.reason, event.size, event.count)))
        elif isinstance(event, ActionChosen):
            items.append((event.t_ns, ExternalAction(event.engine, event.action, event.t_ns)))
    return items


class LogInputSource:
    """External input taken back from a log: yields each item once its ``t_ns`` is reached.

    ``items`` are ``(t_ns, TutorReward | TutorRejected | ExternalAction)`` in log order, as
    :func:`inputs_from_log` gives."""

    def __init__(self, items: Iterable[tuple[int, ExternalInput]]) -> None:
        self._items = list(items)
        self._next = 0

    @classmethod
    def from_log(cls, events: Iterable[object]) -> LogInputSource:
        """The external input of a log's events (header first), by :func:`inputs_from_log`'s rule."""
        return cls(inputs_from_log(events))

    def poll(self, now_ns: int) -> list[ExternalInput]:
        out: list[ExternalInput] = []
        while self._next < len(self._items) and self._items[self._next][0] <= now_ns:
            out.append(self._items[self._next][1])
            self._next += 1
        return out
