"""The fixed tables of the episodic tasks: the right arm's joints, its 8 low start poses, the 4
reach targets, the seeded order in which episodes use them, and the check schedule.

Every low pose leaves the right-hand site clearly below the head site on the shipped atlas body
(at least 0.39 m, measured after the arm settled; ``tests/tasks`` checks it), so an episode never
starts with the task already held and freezing cannot win. The reach targets are right-hand
positions the arm reaches (world frame, metres, the body standing at its start).
"""

from __future__ import annotations

import numpy as np

RIGHT_ARM = ("RArmUsy", "RArmShx", "RArmEly", "RArmElx", "RArmUwy", "RArmMwx")
"""The six right-arm joints a task resets (and the benchmark's agents move and perceive)."""

LOW_POSES: tuple[tuple[float, ...], ...] = (
    # RArmUsy, RArmShx, RArmEly, RArmElx, RArmUwy, RArmMwx (radians); hand below head by about
    (0.0, 1.45, 0.0, 0.0, 0.0, 0.0),      # 0.89 m: arm hanging at the side
    (0.0, 1.2, 0.0, -0.3, 0.0, 0.0),      # 0.81 m: hanging, elbow a little bent
    (0.6, 1.0, 1.0, -0.3, 0.0, 0.3),      # 0.70 m
    (-0.6, 0.9, 0.5, -0.2, 0.5, 0.0),     # 0.68 m
    (0.3, 0.6, 1.5, -0.6, -0.5, 0.4),     # 0.56 m
    (-0.3, 0.5, 2.0, -0.4, 0.3, -0.4),    # 0.63 m
    (0.9, 0.8, 0.3, -0.8, 0.0, 0.6),      # 0.39 m: the highest start
    (-0.9, 1.3, 1.2, -1.0, -0.3, -0.5),   # 0.69 m
)
"""The 8 low start poses of the right arm, in :data:`RIGHT_ARM` order."""

REACH_TARGETS: tuple[tuple[float, float, float], ...] = (
    (0.17, -0.70, 1.62),
    (-0.18, -0.74, 1.68),
    (0.29, -0.64, 1.80),
    (0.33, -0.56, 1.33),
)
"""The 4 reach targets (x, y, z in metres, world frame): right-hand positions of reachable arm poses."""

REACH_POSES: tuple[tuple[float, ...], ...] = (
    (0.5, 0.3, 0.0, -1.2, 0.0, 0.0),
    (-0.5, 0.0, 0.0, -0.8, 0.0, 0.0),
    (0.8, -0.3, 0.5, -0.5, 0.0, 0.0),
    (0.0, 0.6, 1.2, -1.5, 0.0, 0.0),
)
"""The right-arm pose (:data:`RIGHT_ARM` order) each reach target was measured from (within 1 cm)."""

NS = 1_000_000_000


def pose_positions(pose: int) -> dict[str, float]:
    """Low pose ``pose`` as joint name → position."""
    return dict(zip(RIGHT_ARM, LOW_POSES[pose], strict=True))


class SeededOrder:
    """Indices ``0..n-1`` in a seeded order: a fresh permutation of all ``n`` for every block of
    ``n`` episodes, so each block uses each index once (drawn from ``rng`` when a block begins)."""

    def __init__(self, n: int, rng: np.random.Generator) -> None:
        self.n, self.rng = n, rng
        self._block: list[int] = []

    def next(self) -> int:
        if not self._block:
            self._block = [int(i) for i in self.rng.permutation(self.n)][::-1]
        return self._block.pop()


def ns(seconds: float) -> int:
    """Seconds as integer nanoseconds (rounded)."""
    return int(round(seconds * NS))


def checks_per_episode(episode_seconds: float, check_seconds: float) -> int:
    """How many checks an episode has: one every ``check_seconds`` up to and including its end."""
    return ns(episode_seconds) // ns(check_seconds)
