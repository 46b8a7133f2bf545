"""Measuring an episodic task from a log's events: time on task and time to the first success.

:func:`episode_scores` reads ``EpisodeStarted`` and ``TaskChecked`` events (and the run header, for
how many checks an episode has); only complete episodes — every check logged — count, so a run
cut short (or its last episode, whose final check falls on the run's end) never scores a part.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from mhbp.config.model import TaskSection
from mhbp.tasks.poses import checks_per_episode
from recorders.events import EpisodeStarted, Event, RunStarted, TaskChecked


@dataclass(frozen=True)
class EpisodeScore:
    """One complete episode of a task."""

    episode: int
    start_ns: int
    checks: int
    held: int
    """Checks at which the task held."""
    first_success_s: float | None
    """Seconds from the episode's start to its first check that held (None: it never held)."""

    @property
    def time_on_task(self) -> float:
        """The fraction of the episode's checks at which the task held."""
        return self.held / self.checks


def expected_checks(header: RunStarted) -> int:
    """Checks per episode of the run whose header this is (its ``[task]``, or the defaults)."""
    task = header.config.get("task") or {}
    default = TaskSection()
    return checks_per_episode(float(task.get("episode_seconds", default.episode_seconds)),
                              float(task.get("check_seconds", default.check_seconds)))


def episode_scores(events: Iterable[Event]) -> list[EpisodeScore]:
    """The complete episodes among ``events``, in episode order.

    With the run header among the events an episode is complete when it has the header's number
    of checks; without it, the most checks any episode has."""
    expected: int | None = None
    starts: dict[int, int] = {}
    held: dict[int, list[tuple[int, bool]]] = {}
    for event in events:
        if isinstance(event, RunStarted):
            expected = expected_checks(event)
        elif isinstance(event, EpisodeStarted):
            starts[event.episode] = event.t_ns
            held[event.episode] = []
        elif isinstance(event, TaskChecked) and event.episode in held:
            held[event.episode].append((event.t_ns, event.holds))
    if expected is None:
        expected = max((len(c) for c in held.values()), default=0)
    scores = []
    for episode in sorted(starts):
        checks = held[episode]
        if expected == 0 or len(checks) != expected:
            continue
        start = starts[episode]
        first = next(((t - start) / 1e9 for t, ok in checks if ok), None)
        scores.append(EpisodeScore(episode, start, len(checks), sum(ok for _, ok in checks), first))
    return scores


def time_on_task(scores: Iterable[EpisodeScore]) -> float | None:
    """The mean time on task over ``scores`` (None when there is none)."""
    values = [s.time_on_task for s in scores]
    return sum(values) / len(values) if values else None
