"""The agent loop's timers (pure logic): which timers a config schedules, and how they move on."""

from __future__ import annotations

import dataclasses

from mhbp.config.model import RunConfig
from mhbp.run.timers import ORDER, Timers, extra_timer, next_after, ns


def test_missed_ticks_are_skipped_not_bunched() -> None:
    assert next_after(1000, 1000, 1500) == 2000
    assert next_after(1000, 1000, 5000) == 6000, "strictly after now, on the same grid"
    assert next_after(1000, 0, 5000) == 5001


def test_the_baseline_schedules_every_builtin_timer_and_disabled_engines_none() -> None:
    base = RunConfig()
    timers = Timers(base, decision=True, extra=())
    assert set(timers.due) == set(ORDER) - {"task"}, "no task environment without a [task]"
    assert timers.due["joints"] == 0 and timers.due["decision"] == ns(base.decision.interval_seconds)
    quiet = dataclasses.replace(
        base,
        babbling=dataclasses.replace(base.babbling, enabled=False),
        tutor=dataclasses.replace(base.tutor, kind="human"),
        engines=dataclasses.replace(base.engines, extra=("curiosity",)),
    )
    timers = Timers(quiet, decision=False, extra=quiet.engines.extra)
    assert set(timers.due) == {"joints", "brainstorm", extra_timer("curiosity")}


def test_every_keeps_the_grid_after_resets_from_now() -> None:
    timers = Timers(RunConfig(), decision=True, extra=())
    timers.every("decision", ns(1.0), ns(2.5))
    assert timers.due["decision"] == ns(3.0)
    timers.after("brainstorm", ns(3.0), ns(2.5))
    assert timers.due["brainstorm"] == ns(5.5)
    assert timers.is_due("joints", 0) and not timers.is_due("decision", ns(2.9))
    assert timers.next_due(ns(100)) == 0
    assert timers.next_due(-1) == -1
