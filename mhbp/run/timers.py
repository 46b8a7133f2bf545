"""The agent loop's timers: which engine is due when, on simulation time (integer nanoseconds).

Built-in timers fire in the fixed order of :data:`ORDER` (the task environment, joint states,
scripted tutor, babbling, brainstorm, Decision Engine), then each extra engine in ``engines.extra`` order. A timer that is
not scheduled (its engine disabled, its interval 0) never fires; a missed tick is skipped, not
bunched (:func:`next_after`).
"""

from __future__ import annotations

from collections.abc import Iterable

from mhbp.config.model import RunConfig

NS = 1_000_000_000
ORDER = ("task", "joints", "tutor", "babbling", "brainstorm", "decision")
"""The built-in timers in firing order."""


def ns(seconds: float) -> int:
    """Seconds as integer nanoseconds (rounded)."""
    return int(round(seconds * NS))


def next_after(due: int, period: int, now: int) -> int:
    """The first ``due + k * period`` strictly after ``now`` (missed ticks are skipped, not bunched)."""
    if period <= 0:
        return now + 1
    nxt = due + period
    if nxt <= now:
        nxt += ((now - nxt) // period + 1) * period
    return nxt


def extra_timer(spec: str) -> str:
    """The timer name of the extra engine named ``spec`` in ``engines.extra``."""
    return f"extra:{spec}"


class Timers:
    """When each scheduled timer is due next (``due``: timer name → simulation time in ns)."""

    def __init__(self, config: RunConfig, *, decision: bool, extra: Iterable[str]) -> None:
        c = config
        self.due: dict[str, int] = {}
        if c.task.kind != "none":
            self.due["task"] = 0  # the environment says when it is due next (``at``)
        if c.run.joint_state_hz > 0:
            self.due["joints"] = 0
        if c.tutor.kind == "scripted" and c.tutor.interval_seconds > 0:
            self.due["tutor"] = ns(c.tutor.interval_seconds)
        if c.babbling.enabled and c.babbling.interval_seconds > 0 and c.babbling.own_timer:
            self.due["babbling"] = ns(c.babbling.interval_seconds)
        if c.brainstorm.enabled and c.brainstorm.interval_seconds > 0:
            self.due["brainstorm"] = ns(c.brainstorm.interval_seconds)
        if decision and c.decision.interval_seconds > 0:
            self.due["decision"] = ns(c.decision.interval_seconds)
        for spec in extra:
            self.due[extra_timer(spec)] = ns(c.engines.interval_seconds)

    def is_due(self, name: str, now: int) -> bool:
        """Whether timer ``name`` is scheduled and due at ``now``."""
        due = self.due.get(name)
        return due is not None and due <= now

    def next_due(self, end_ns: int) -> int:
        """The earliest due time, or ``end_ns`` when that comes first."""
        return min([end_ns, *self.due.values()])

    def every(self, name: str, period_ns: int, now: int) -> None:
        """Timer ``name`` fires again on its fixed grid (``due + k * period``), after ``now``."""
        self.due[name] = next_after(self.due[name], period_ns, now)

    def at(self, name: str, t_ns: int | None) -> None:
        """Timer ``name`` fires next at ``t_ns`` (None: never again)."""
        if t_ns is None:
            self.due.pop(name, None)
        else:
            self.due[name] = t_ns

    def after(self, name: str, delay_ns: int, now: int) -> None:
        """Timer ``name`` fires again ``delay_ns`` after ``now``."""
        self.due[name] = now + delay_ns
