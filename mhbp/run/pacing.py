"""``--realtime``: keep simulated time from running ahead of the wall clock."""

from __future__ import annotations

import time


class Pacer:
    """Called with the simulation time at each loop step; sleeps while the simulation is ahead.

    ``wall0`` is the wall-clock instant simulation time 0 corresponds to (set when the run starts)."""

    def __init__(self) -> None:
        self.wall0 = time.perf_counter()

    def __call__(self, now_ns: int) -> None:
        ahead = self.wall0 + now_ns / 1e9 - time.perf_counter()
        if ahead > 0:
            time.sleep(ahead)
