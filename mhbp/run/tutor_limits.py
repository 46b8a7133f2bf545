"""How many refused tutor messages reach the log: a burst, then one aggregated event a second, then none.

Anyone on the machine can connect to a recording's tutor socket, and every refused message used
to become one ``input_rejected`` event (300 in 0.04 s). :class:`RejectionGate` lets the first
``BURST`` rejections through one by one (a person's typo stays visible as it was), then at most one
aggregated rejection per wall-clock second that carries how many messages it stands for
(``count``), and after ``MAX_LOGGED`` events per run nothing more (the last one says so). The
recording still answers every message with its reason; only the log is spared.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from mhbp.run.tutor_protocol import TutorRejected

BURST = 10
"""Rejections logged one by one before aggregation starts (refilled at one per second)."""
MAX_LOGGED = 100
"""Most ``input_rejected`` events one recording logs."""
_CAPPED = "; further refused messages of this run are not logged"


class RejectionGate:
    """Turns refused messages into the few :class:`TutorRejected` items the log gets (thread-safe)."""

    def __init__(self, clock: Callable[[], float] = time.monotonic, *, burst: int = BURST, cap: int = MAX_LOGGED) -> None:
        self._clock = clock
        self._burst, self._cap = burst, cap
        self._tokens = float(burst)
        self._last = clock()
        self._logged = 0
        self._held: TutorRejected | None = None
        self._lock = threading.Lock()
        self.refused = 0
        """Messages refused in all (logged or not)."""

    def _refill(self) -> None:
        now = self._clock()
        self._tokens = min(float(self._burst), self._tokens + (now - self._last))
        self._last = now

    def _emit(self, item: TutorRejected) -> TutorRejected:
        self._logged += 1
        self._tokens -= 1
        if self._logged == self._cap:
            item = TutorRejected(item.reason + _CAPPED, item.size, item.count)
        return item

    def reject(self, item: TutorRejected) -> TutorRejected | None:
        """One refused message: the item to log now, or None when it is held (aggregated) or capped."""
        with self._lock:
            self.refused += item.count
            if self._logged >= self._cap:
                return None
            self._refill()
            if self._held is None and self._tokens >= 1:
                return self._emit(item)
            if self._held is None:
                self._held = item
            else:
                held = self._held
                self._held = TutorRejected(held.reason, max(held.size, item.size), held.count + item.count)
            return None

    def take(self, *, final: bool = False) -> TutorRejected | None:
        """The aggregated item due for the log now, if any (``final``: whatever is held, at the end of a run)."""
        with self._lock:
            self._refill()
            if self._held is None or self._logged >= self._cap or not (final or self._tokens >= 1):
                return None
            held, self._held = self._held, None
            return self._emit(held)
