"""Understanding Engine (thesis 3.3.5): feedback becomes Reward nodes (``FeedbackGiven`` events).

Sources:
* the scripted tutor: every ``tutor.interval_seconds`` it looks at the body and, with probability
  ``tutor.probability`` ("sometimes"), rewards the task when it is met (and penalises when it is
  not, if ``tutor.penalize_otherwise``). It draws from its own stream, one number per look;
* pain: a clipped move becomes a ``pain.penalty`` Reward, but only when ``pain.recorded`` (the
  thesis did not record pain before experiment 7);
* painless moves: a move without pain earns ``pain.painless_reward`` when it is > 0 (experiment 9);
* a human tutor's message from the socket (``mhbp tutor reward``);
* an episodic task's check (``[task]``, ``mhbp.tasks``): :meth:`UnderstandingEngine.from_task`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from mhbp.engines.base import EngineContext
from mhbp.errors import BodyError
from mhbp.registry import Registry
from recorders.events import FeedbackGiven, MicroActionExecuted

if TYPE_CHECKING:
    from mhbp.body.controller import Controller

TutorTask = Callable[["Controller"], bool]
TUTOR_TASKS: Registry[TutorTask] = Registry("scripted tutor task")
"""What the scripted tutor rewards, by name (``tutor.task``)."""


def _above_head(site: str) -> TutorTask:
    def met(body: Controller) -> bool:
        return float(body.site_position(site)[2]) > float(body.site_position("head")[2])

    met.__doc__ = f"the {site.replace('_', ' ')} is higher than the head"
    met.sites = (site, "head")  # type: ignore[attr-defined]
    return met


def _no_task(body: Controller) -> bool:
    """never met: the scripted tutor gives no feedback"""
    return False


_no_task.sites = ()  # type: ignore[attr-defined]
TUTOR_TASKS.register("none", _no_task)
TUTOR_TASKS.register("right_hand_above_head", _above_head("right_hand"))
TUTOR_TASKS.register("left_hand_above_head", _above_head("left_hand"))


def _both_hands(body: Controller) -> bool:
    """both hands are higher than the head"""
    return _above_head("right_hand")(body) and _above_head("left_hand")(body)


_both_hands.sites = ("right_hand", "left_hand", "head")  # type: ignore[attr-defined]
TUTOR_TASKS.register("both_hands_above_head", _both_hands)


class UnderstandingEngine:
    """Turns tutor signals, pain and painless moves into ``FeedbackGiven`` events."""

    name = "understanding"

    def __init__(self, ctx: EngineContext, *, tutor_rng: np.random.Generator | None = None) -> None:
        self.ctx = ctx
        self.config = ctx.config
        self.tutor_rng = tutor_rng if tutor_rng is not None else ctx.rng.spawn(1)[0]
        """The scripted tutor's own stream (the agent passes the run's ``tutor`` stream)."""
        self.task: TutorTask = TUTOR_TASKS.get(self.config.tutor.task)
        if self.config.tutor.kind == "scripted":
            self._check_sites()

    def _check_sites(self) -> None:
        """Refuse, before the run starts, a scripted task the body has no sites for."""
        body = getattr(self.ctx.body, "body", None)
        have = set(getattr(body, "sites", ()) or ())
        missing = [s for s in getattr(self.task, "sites", ()) if s not in have]
        if body is not None and missing:
            raise BodyError(
                f"the scripted tutor's task '{self.config.tutor.task}' needs site(s) {', '.join(missing)}, "
                f"which body '{body.name}' does not have (sites: {', '.join(sorted(have)) or 'none'})",
                hint="record with --tutor none or --tutor human, or add those sites to the MJCF",
            )

    # ------------------------------------------------------------------ pain / painless
    def on_micro(self, event: MicroActionExecuted) -> list[FeedbackGiven]:
        """Feedback about one executed micro-action: pain, or a painless-move reward."""
        pain = self.config.pain
        is_move = event.joint is not None and event.commanded is not None
        if event.pain and pain.recorded:
            return [self._reward(event.t_ns, pain.penalty, "pain", f"{event.function} {event.joint} clipped", event.action_id)]
        if not event.pain and is_move and pain.painless_reward > 0:
            return [self._reward(event.t_ns, pain.painless_reward, "painless", f"{event.function} {event.joint}", event.action_id)]
        return []

    # ------------------------------------------------------------------ tutors
    def scripted_check(self, now_ns: int) -> list[FeedbackGiven]:
        """One look of the scripted tutor at the body (draws exactly one number per look)."""
        tutor = self.config.tutor
        chance = float(self.tutor_rng.random())
        if chance >= tutor.probability:
            return []
        if self.task(self.ctx.body):
            return [self._reward(now_ns, tutor.reward, "tutor", f"scripted: {tutor.task}")]
        if tutor.penalize_otherwise:
            return [self._reward(now_ns, tutor.penalty, "tutor", f"scripted: not {tutor.task}")]
        return []

    def from_tutor(self, now_ns: int, value: float, note: str = "") -> FeedbackGiven:
        """A human tutor's reward (from the socket), applied at ``now_ns``."""
        return self._reward(now_ns, float(value), "tutor", note)

    def from_task(self, now_ns: int, value: float, note: str = "") -> FeedbackGiven:
        """A task check's reward (the environment of ``[task]`` decides it), applied at ``now_ns``."""
        return self._reward(now_ns, float(value), "task", note)

    def _reward(self, t_ns: int, value: float, source: str, note: str, action_id: int | None = None) -> FeedbackGiven:
        return FeedbackGiven(t_ns=t_ns, reward_id=self.ctx.ids.next(), value=float(value), source=source, note=note, action_id=action_id)
