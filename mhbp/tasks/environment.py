"""The episodic task environment (``[task]``): resets the right arm, checks the task, rewards.

The agent loop runs it on its ``task`` timer, first in the firing order. Episode ``k`` starts at
``k * episode_seconds`` (the first at t = 0): the whole body is put back as it started (the free
root too, so a body that fell over stands again; ``Controller.reset_body``) and the right arm's
six joints are set to one of the 8 low poses (:mod:`mhbp.tasks.poses`; position, zero velocity, the motor targets and the
controller's remembered positions), in a seeded order (a permutation per block of 8 episodes from
``named_stream(seed, "task")``), and an ``EpisodeStarted`` is logged. ``reach`` also picks one of
4 targets (a permutation per block of 4 from ``named_stream(seed, "task.targets")``) and gives it
as the perceptions ``Target.x``/``.y``/``.z`` (``PerceptionRecorded(source="task")``).

Checks come at ``start + j * check_seconds``, ``j = 1 .. n`` (``n = episode_seconds //
check_seconds``); when a check and a new episode fall on the same instant the check comes first.
Each check draws one number ``u`` from ``named_stream(seed, "task.checks")`` and logs a
``TaskChecked``; with ``rewards = "task"`` it rewards ``task.reward`` when the task holds and
``u < probability``, with ``"shuffled"`` when ``u < shuffled_rate`` whether it holds or not. The
reward is a ``FeedbackGiven(source="task")`` made by the Understanding Engine, logged after the
``TaskChecked``. A timer that fires late (a long micro-action) makes every check that fell due,
in order, at the instant it fires. A check due at the run's very end is not made (the loop stops
first), so a run of ``k`` whole episodes scores ``k - 1`` unless it runs a step longer (the
benchmark's presets do).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from mhbp.config.model import TASK_KINDS, TASK_REWARDS, RunConfig
from mhbp.errors import BodyError, ConfigError, did_you_mean
from mhbp.ids import IdCounter
from mhbp.seeding import named_stream
from mhbp.tasks.poses import (
    LOW_POSES,
    REACH_TARGETS,
    RIGHT_ARM,
    SeededOrder,
    checks_per_episode,
    ns,
    pose_positions,
)
from recorders.events import EpisodeStarted, Event, FeedbackGiven, PerceptionRecorded, TaskChecked

if TYPE_CHECKING:
    from mhbp.body.controller import Controller

TARGET_NAMES = ("Target.x", "Target.y", "Target.z")
"""The perception names a ``reach`` episode gives its target as."""

SITES = {"arm-over-head": ("right_hand", "head"), "arm-over-head-distractor": ("right_hand", "head"),
         "reach": ("right_hand",)}
"""The body sites each task's check reads."""


def check_task_config(config: RunConfig) -> None:
    """Refuse a ``[task]`` the environment cannot run, with one line naming the key and the fix."""
    t = config.task
    if t.kind not in TASK_KINDS:
        raise ConfigError(f"task.kind = {t.kind!r} is not a task{did_you_mean(t.kind, TASK_KINDS)}; "
                          f"use one of {', '.join(TASK_KINDS)}")
    if t.rewards not in TASK_REWARDS:
        raise ConfigError(f"task.rewards = {t.rewards!r} is not a reward rule{did_you_mean(t.rewards, TASK_REWARDS)}; "
                          f"use one of {', '.join(TASK_REWARDS)}")
    if t.kind != "none" and checks_per_episode(t.episode_seconds, t.check_seconds) < 1:
        raise ConfigError(f"task.check_seconds = {t.check_seconds!r} is longer than task.episode_seconds = "
                          f"{t.episode_seconds!r}, so an episode would have no check",
                          hint="make check_seconds at most episode_seconds")


class TaskEnvironment:
    """Runs the ``[task]`` of one run on the controller; :meth:`fire` returns the events now due."""

    def __init__(self, config: RunConfig, seed: int, controller: Controller, ids: IdCounter,
                 reward: Callable[[int, float, str], FeedbackGiven]) -> None:
        check_task_config(config)
        self.config, self.task = config, config.task
        self.controller, self.ids = controller, ids
        self._reward = reward
        """``reward(t_ns, value, note)``: the Understanding Engine's task reward."""
        self.kind = self.task.kind
        self.enabled = self.kind != "none"
        self._episode_ns = ns(self.task.episode_seconds)
        self._check_ns = ns(self.task.check_seconds)
        self.checks = checks_per_episode(self.task.episode_seconds, self.task.check_seconds)
        self._poses = SeededOrder(len(LOW_POSES), named_stream(seed, "task"))
        self._targets = SeededOrder(len(REACH_TARGETS), named_stream(seed, "task.targets"))
        self._check_rng = named_stream(seed, "task.checks")
        self.episode = -1
        """The current episode (-1 before the first one starts)."""
        self.target: tuple[float, ...] = ()
        self._start_ns = 0
        self._next_check = 0
        """Index ``j`` of the current episode's next check (``checks + 1``: none left)."""
        if self.enabled:
            self._check_body()

    def _check_body(self) -> None:
        missing = [m for m in RIGHT_ARM if m not in self.controller.motors]
        body = self.controller.body
        missing_sites = [s for s in SITES[self.kind] if s not in body.sites]
        if missing or missing_sites:
            what = ", ".join([*(f"motor {m}" for m in missing), *(f"site {s}" for s in missing_sites)])
            raise BodyError(f"task '{self.kind}' needs {what}, which body '{body.name}' does not have",
                            hint="record this task with the atlas body, or set task.kind = \"none\"")

    # ------------------------------------------------------------------ schedule
    def next_due(self) -> int | None:
        """When the environment acts next (None without a task)."""
        if not self.enabled:
            return None
        next_episode = (self.episode + 1) * self._episode_ns
        if self.episode >= 0 and self._next_check <= self.checks:
            return min(self._start_ns + self._next_check * self._check_ns, next_episode)
        return next_episode

    def fire(self, now: int) -> list[Event]:
        """Everything due at or before ``now``, in order (checks before a new episode), at ``now``."""
        events: list[Event] = []
        while True:
            due = self.next_due()
            if due is None or due > now:
                return events
            if self.episode >= 0 and self._next_check <= self.checks \
                    and self._start_ns + self._next_check * self._check_ns == due:
                events.extend(self._check(now))
            else:
                events.extend(self._start_episode(now))

    # ------------------------------------------------------------------ acting
    def _start_episode(self, now: int) -> list[Event]:
        self.episode += 1
        self._start_ns = self.episode * self._episode_ns
        self._next_check = 1
        pose = self._poses.next()
        positions = pose_positions(pose)
        self.controller.reset_body(positions)
        self.target = REACH_TARGETS[self._targets.next()] if self.kind == "reach" else ()
        events: list[Event] = [EpisodeStarted(t_ns=now, episode=self.episode, task=self.kind, pose=pose,
                                              positions=positions, target=self.target)]
        for name, value in zip(TARGET_NAMES, self.target):
            events.append(PerceptionRecorded(t_ns=now, perception_id=self.ids.next(), name=name, value=float(value),
                                             action_id=None, source="task"))
        return events

    def holds(self) -> bool:
        """Whether the task holds now (read from the body's sites)."""
        hand = self.controller.site_position("right_hand")
        if self.kind == "reach":
            return bool(np.linalg.norm(hand - np.asarray(self.target)) <= self.task.reach_radius)
        return bool(float(hand[2]) > float(self.controller.site_position("head")[2]))

    def _check(self, now: int) -> list[Event]:
        j = self._next_check
        self._next_check += 1
        holds = self.holds()
        u = float(self._check_rng.random())
        if self.task.rewards == "shuffled":
            give = u < self.task.shuffled_rate
        else:
            give = holds and u < self.task.probability
        value = float(self.task.reward) if give else 0.0
        events: list[Event] = [TaskChecked(t_ns=now, episode=self.episode, check=j, holds=holds, reward=value)]
        if give:
            note = f"task {self.kind}: episode {self.episode} check {j}" + (" (shuffled)" if self.task.rewards == "shuffled" else "")
            events.append(self._reward(now, value, note))
        return events
