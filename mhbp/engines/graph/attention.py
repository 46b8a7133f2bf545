"""Which motor to perceive first (pure logic).

After the world has moved the arm (a surprise: an episode's reset) every motor reading is stale,
and perceiving all of them before acting costs a micro-action each. The engine learns, per
motor, how far from the goal point its first reading after a surprise usually is (a running mean
of the absolute gap, in radians), and perceives — and so can move back — the motors with the
largest usual gap first. Before any data every motor's priority is equal and the motors keep
their own order.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence


class Priorities:
    """Running mean of each motor's gap to the goal right after a surprise."""

    def __init__(self, motors: Sequence[str]) -> None:
        self.motors = tuple(motors)
        self._sum = {m: 0.0 for m in self.motors}
        self._n = {m: 0 for m in self.motors}

    def observe(self, motor: str, gap: float) -> None:
        if motor in self._sum:
            self._sum[motor] += abs(float(gap))
            self._n[motor] += 1

    def priority(self, motor: str) -> float:
        n = self._n.get(motor, 0)
        return self._sum[motor] / n if n else 0.0

    def order(self, motors: Iterable[str] | None = None) -> list[str]:
        """``motors`` (default all) by priority, highest first; equals keep the motors' order."""
        chosen = self.motors if motors is None else tuple(motors)
        index = {m: i for i, m in enumerate(self.motors)}
        return sorted(chosen, key=lambda m: (-self.priority(m), index.get(m, len(index))))
