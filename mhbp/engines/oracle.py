"""The oracle: a scripted raise-the-arm agent, the ceiling of the learning benchmark.

It is no learner: each tick (``engines.interval_seconds``) it looks at the body's sites (read-only,
``ctx.body.site_position``; only this scripted engine may) and, when the task does not hold,
makes one macro-action of absolute moves (``function_0002``) that solves it — for the
arm-over-head tasks the shoulder straight up (``RArmShx`` = -1.5) and the elbow straight
(``RArmElx`` = 0), for ``reach`` the arm pose the current target was measured from (the target it
perceives: the ``Target.x/y/z`` perceptions through ``on_event``). While its macro-action runs
it makes no other. It acts only through micro-actions, like every agent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mhbp.config.fields import ranged
from mhbp.engines.base import EngineContext
from mhbp.tasks.environment import TARGET_NAMES
from mhbp.tasks.poses import REACH_POSES, REACH_TARGETS, RIGHT_ARM, ns
from recorders.events import Event, MacroActionCreated, MicroCall, PerceptionRecorded

RAISED = (("RArmShx", -1.5), ("RArmElx", 0.0))
"""The arm-over-head solution: shoulder up, elbow straight (every low pose ends above the head)."""


@dataclass(frozen=True)
class OracleConfig:
    """``[engines.oracle]``."""

    margin: float = ranged(0.05, 0, 1.0)
    """Arm-over-head: act while the right hand is less than this (m) above the head."""


class OracleEngine:
    """Scripted: solves the task whenever it does not hold (reads the body's sites)."""

    name = "oracle"
    Config = OracleConfig

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.settings: OracleConfig = ctx.settings if ctx.settings is not None else OracleConfig()
        self._busy_until = -1
        self._target: dict[str, float] = {}

    def on_event(self, index: int, event: Event) -> None:
        if isinstance(event, PerceptionRecorded) and event.name in TARGET_NAMES:
            self._target[event.name] = event.value

    def tick(self, now_ns: int) -> list[Event]:
        if now_ns < self._busy_until:
            return []
        moves = self._moves()
        if not moves:
            return []
        calls = tuple(MicroCall("function_0002", {"motor": m, "position": v, "multiplier": 1.0}) for m, v in moves)
        self._busy_until = now_ns + len(calls) * ns(self.ctx.config.run.micro_action_seconds)
        return [MacroActionCreated(t_ns=now_ns, action_id=self.ctx.ids.next(), engine=self.name, calls=calls,
                                   direction="out")]

    def _moves(self) -> list[tuple[str, float]]:
        body = self.ctx.body
        hand = body.site_position("right_hand")
        if self.ctx.config.task.kind == "reach":
            if len(self._target) < len(TARGET_NAMES):
                return []
            target = np.array([self._target[n] for n in TARGET_NAMES])
            if float(np.linalg.norm(hand - target)) <= self.ctx.config.task.reach_radius / 2:
                return []
            nearest = int(np.argmin([np.linalg.norm(target - np.array(t)) for t in REACH_TARGETS]))
            return list(zip(RIGHT_ARM, REACH_POSES[nearest], strict=True))
        if float(hand[2]) - float(body.site_position("head")[2]) > self.settings.margin:
            return []
        return list(RAISED)
