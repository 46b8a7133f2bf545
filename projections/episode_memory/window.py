"""The newest perception readings of a run (``getCurrentState``), kept from the events as they come."""

from __future__ import annotations

import bisect

from projections.episode_memory.records import Reading


class PerceptionWindow:
    """The ``capacity`` newest readings in ``(t_ns, id)`` order, exactly what
    ``decision_current_perceptions`` returns for any ``limit`` up to ``capacity``."""

    def __init__(self, capacity: int) -> None:
        if capacity < 1:
            raise ValueError(f"a perception window needs a capacity of at least 1, got {capacity}")
        self.capacity = capacity
        self._keys: list[tuple[int, int]] = []
        """Ascending ``(t_ns, id)``."""
        self._rows: dict[int, Reading] = {}

    def add(self, reading: Reading) -> None:
        key = (reading.t_ns, reading.id)
        if len(self._keys) >= self.capacity and key < self._keys[0]:
            return
        if not self._keys or key > self._keys[-1]:
            self._keys.append(key)
        else:
            bisect.insort(self._keys, key)
        self._rows[reading.id] = reading
        if len(self._keys) > self.capacity:
            _, dropped = self._keys.pop(0)
            del self._rows[dropped]

    def newest(self, limit: int) -> list[Reading]:
        """At most ``limit`` readings, newest first."""
        if limit > self.capacity:
            raise ValueError(f"the perception window holds {self.capacity} readings; {limit} were asked for")
        keys = self._keys[-limit:] if limit > 0 else []
        return [self._rows[i] for _, i in reversed(keys)]
