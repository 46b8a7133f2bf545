"""Exploring before the first reward (pure logic; randomness handed in).

While a context has no goal the engine *jumps*: it moves ``joints`` motors, drawn at random, to
positions drawn uniformly within ``reach`` radians of where they are and inside their declared
ranges (a margin away from the ends, so a jump never clips and never hurts). A relative move of
one joint by a fixed step (a random walk) revisits the same few poses; a jump puts the arm
somewhere new at every check, so a small rewarded region (the reach task's 0.15 m around a
target, about 2% of the arm's poses) is found two to three times as fast (``LEARNING.md``: the
exploration study). Jumps bounded to 1.5 rad are as fast as jumps anywhere in the range, and
unlike those they never throw the free-standing body over.

Through the perceived goal: once another context has a goal (another reach target was found),
a jump heads, with probability ``near``, for positions drawn around the goal of the context
whose readings are nearest to the current one (``spread`` radians of Gaussian spread, still at
most ``reach`` from where each motor is): nearby targets are reached by similar arm poses. A
context whose own goal fell out of favour searches around that goal the same way.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

MARGIN = 0.02
"""Radians kept from each end of a motor's range."""


def jump(belief: Mapping[str, float], motors: Sequence[str], ranges: Mapping[str, tuple[float, float]],
         joints: int, reach: float, rng: np.random.Generator, *, around: np.ndarray | None = None,
         near: float = 0.0, spread: float = 0.5) -> list[tuple[str, float]]:
    """``(motor, delta)`` moves of ``joints`` motors (in ``motors`` order), each to a uniform position
    within ``reach`` of where it is and inside its range; with probability ``near`` (when ``around``,
    a point over ``motors``, is given) to positions drawn around ``around`` instead."""
    count = max(1, min(int(joints), len(motors)))
    chosen = sorted(int(i) for i in rng.choice(len(motors), size=count, replace=False))
    guided = around is not None and float(rng.random()) < near
    moves = []
    for i in chosen:
        motor = motors[i]
        at = float(belief[motor])
        low, high = ranges[motor]
        low, high = max(low + MARGIN, at - reach), min(high - MARGIN, at + reach)
        if guided:
            assert around is not None
            target = min(max(float(around[i]) + spread * float(rng.standard_normal()), low), high)
        else:
            target = float(rng.uniform(low, high)) if high > low else (low + high) / 2
        moves.append((motor, target - at))
    return moves
