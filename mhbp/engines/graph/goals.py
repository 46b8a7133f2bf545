"""Goals: where the rewards were, per context, and the contexts themselves (pure logic).

A **context** is what the world tells the agent that it does not move: the readings of its
context channels (the reach task's perceived target, a cue). Readings within ``tolerance`` of a
known context (largest per-channel difference) are that context; others found a new one. With no
context channels there is one context, -1 (:data:`NO_CONTEXT`).

A **point** is an exact position of the motors, with what happened there: the weighted rewards
that arrived while the arm was there (a reward is credited to where the arm was when it came,
which may be half-way through a macro-action) and the arrivals (the agent's States made there).
Its mean is its reward sum over its arrivals plus ``pseudo_count`` (a point rewarded often beats
one rewarded once). A point is *out of favour* once ``patience`` arrivals in a row earned
nothing (the world changed, or the reward came while the arm passed by); a reward there brings
it back, and so does the next reset (:meth:`GoalPoints.forgive`): the free-standing body sways
differently from one episode to the next, so a point that failed in one may pay in the next. The **goal** of a context is its point in favour with the best mean, if that is above
0. Unlike a merged state's centre (the mean of every member, rewarded or not) the goal is a place
the reward was actually earned, so approaching it cannot stall in a corner of a merged state
that was rewarded elsewhere; and when the body's sway pushes the hand out of a small rewarded
region (the reach task's ball around a target) at the goal, patience moves the goal to the next
best point rewarded before. (A goal at the reward-weighted centre of the rewarded points near the
best one was tried and measured worse: the engine stayed at that centre while the points that
made it, never visited, kept their favour.)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

NO_CONTEXT = -1
"""The context of a run whose context channels were never perceived."""
POINT_DIGITS = 6
"""A point's readings are rounded to this many decimals to name it (readings repeat exactly)."""


class Contexts:
    """Context ids of context readings (see the module docstring)."""

    def __init__(self, tolerance: float) -> None:
        self.tolerance = float(tolerance)
        self._known: list[np.ndarray] = []

    def __len__(self) -> int:
        return len(self._known)

    def id_of(self, values: Sequence[float]) -> int:
        """The id of these readings (:data:`NO_CONTEXT` without any); a new id for readings unlike every known context."""
        if not len(values):
            return NO_CONTEXT
        vector = np.asarray(values, dtype=float)
        for i, known in enumerate(self._known):
            if known.shape == vector.shape and float(np.max(np.abs(known - vector))) <= self.tolerance:
                return i
        self._known.append(vector)
        return len(self._known) - 1

    def vector(self, context: int) -> np.ndarray | None:
        return self._known[context] if 0 <= context < len(self._known) else None


@dataclass
class _Point:
    vector: np.ndarray
    reward: float = 0.0
    arrivals: int = 0
    streak: int = 0
    """Arrivals since its last reward."""


def _key(vector: np.ndarray) -> tuple[float, ...]:
    return tuple(round(float(v), POINT_DIGITS) for v in vector)


class GoalPoints:
    """Per context, the points the arm was at and their rewards; the goal is where they were best."""

    def __init__(self, pseudo_count: float, patience: int = 10) -> None:
        self.pseudo_count = float(pseudo_count)
        self.patience = int(patience)
        self._points: dict[int, dict[tuple[float, ...], _Point]] = {}
        self._rewarded: dict[int, set[tuple[float, ...]]] = {}
        self._best: dict[int, tuple[float, ...] | None] = {}

    def _point(self, context: int, vector: np.ndarray) -> tuple[tuple[float, ...], _Point]:
        key = _key(vector)
        points = self._points.setdefault(context, {})
        point = points.get(key)
        if point is None:
            point = points[key] = _Point(np.asarray(vector, dtype=float).copy())
        return key, point

    def _changed(self, context: int) -> None:
        self._best.pop(context, None)

    def arrive(self, context: int, vector: np.ndarray) -> None:
        """The agent made a State at ``vector`` in ``context``."""
        key, point = self._point(context, vector)
        point.arrivals += 1
        point.streak += 1
        if key in self._rewarded.get(context, ()):
            self._changed(context)

    def reward(self, context: int, vector: np.ndarray, value: float) -> None:
        """A weighted reward ``value`` came while the arm was at ``vector`` in ``context``."""
        if not value:
            return
        key, point = self._point(context, vector)
        point.reward += float(value)
        if value > 0:
            point.streak = 0
        self._rewarded.setdefault(context, set()).add(key)
        self._changed(context)

    def forgive(self, context: int) -> None:
        """Every point of ``context`` back in favour (the world reset the arm: a new episode)."""
        points = self._points.get(context, {})
        for key in self._rewarded.get(context, ()):
            points[key].streak = 0
        self._changed(context)

    def mean(self, context: int, key: tuple[float, ...]) -> float:
        point = self._points[context][key]
        return point.reward / (point.arrivals + self.pseudo_count)

    def _favoured(self, context: int) -> list[tuple[float, ...]]:
        points = self._points.get(context, {})
        return [k for k in sorted(self._rewarded.get(context, ())) if points[k].streak < self.patience]

    def goal(self, context: int) -> np.ndarray | None:
        """The point in favour of ``context`` with the best mean (None until one's mean is above 0)."""
        if context not in self._best:
            best, best_value = None, 0.0
            for key in self._favoured(context):
                value = self.mean(context, key)
                if value > best_value + 1e-12:
                    best, best_value = key, value
            self._best[context] = best
        key = self._best[context]
        return None if key is None else self._points[context][key].vector

    def best_ever(self, context: int) -> np.ndarray | None:
        """The point of ``context`` with the best mean, in favour or not (None if none is above 0)."""
        best, best_value = None, 0.0
        for key in sorted(self._rewarded.get(context, ())):
            value = self.mean(context, key)
            if value > best_value + 1e-12:
                best, best_value = key, value
        return None if best is None else self._points[context][best].vector

    def goal_value(self, context: int) -> float:
        """The goal's mean reward (0 without a goal)."""
        if self.goal(context) is None:
            return 0.0
        key = self._best[context]
        assert key is not None
        return self.mean(context, key)

    def contexts_with_goals(self) -> list[int]:
        return [c for c in sorted(self._rewarded) if self.goal(c) is not None]

    def points(self, context: int) -> int:
        return len(self._points.get(context, {}))
