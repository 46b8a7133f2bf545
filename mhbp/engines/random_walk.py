"""The reference random walker: every tick one random right-arm joint moves ±``step`` radians.

Each tick (``engines.interval_seconds``; the benchmark uses 0.5 s) it draws one of the six
right-arm joints and a sign from its own stream (``ctx.rng``) and makes a one-call macro-action
``function_0007`` (a relative move; with ``f0007_perceives`` the moved joint is perceived too).
It neither perceives on purpose nor learns: its time on task is the task's chance level.
"""

from __future__ import annotations

from dataclasses import dataclass

from mhbp.config.fields import ranged
from mhbp.engines.base import EngineContext
from mhbp.tasks.poses import RIGHT_ARM
from recorders.events import Event, MacroActionCreated, MicroCall


@dataclass(frozen=True)
class RandomWalkConfig:
    """``[engines.random-walk]``."""

    step: float = ranged(0.4, 0, 10.0)
    """Size of each move (radians), up or down with equal chance."""


class RandomWalkEngine:
    """Moves one random right-arm joint by ±``step`` every tick."""

    name = "random-walk"
    Config = RandomWalkConfig

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.settings: RandomWalkConfig = ctx.settings if ctx.settings is not None else RandomWalkConfig()

    def tick(self, now_ns: int) -> list[Event]:
        motor = RIGHT_ARM[int(self.ctx.rng.integers(len(RIGHT_ARM)))]
        delta = self.settings.step if self.ctx.rng.random() < 0.5 else -self.settings.step
        call = MicroCall("function_0007", {"motor": motor, "delta": float(delta)})
        return [MacroActionCreated(t_ns=now_ns, action_id=self.ctx.ids.next(), engine=self.name, calls=(call,),
                                   direction="out")]
