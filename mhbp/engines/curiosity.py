"""The curiosity engine: an example "Engine X" with intrinsic motivation (thesis 3.3.5, table 12).

Each tick it asks the episode memory how many distinct perception names the run has perceived;
when that number grew since its previous tick, it gives an intrinsic reward of ``[engines.curiosity] reward``
per newly perceived name — a reward for exploring the body, not for pleasing a tutor. It reads
only the episode memory (``ctx.memory``) and writes nothing but events.

Enable it with ``[engines] extra = ["curiosity"]``. A new engine is the same: one class with
``name``, ``__init__(ctx)``, ``tick(now_ns)`` and, if it has settings, a frozen dataclass ``Config``
(its ``[engines.<name>]`` table); named in ``extra`` as ``"package.module:Class"``, by an entry point
of the group ``mhbp.engines``, or by a name registered in :mod:`mhbp.registry`.
"""

from __future__ import annotations

from dataclasses import dataclass

from mhbp.config.fields import ranged
from mhbp.engines.base import EngineContext
from recorders.events import Event, FeedbackGiven


@dataclass(frozen=True)
class CuriosityConfig:
    """``[engines.curiosity]``."""

    reward: float = ranged(0.1, -1_000.0, 1_000.0)
    """Intrinsic reward per perception name perceived for the first time."""


class CuriosityEngine:
    """Rewards perceiving a perception name for the first time (intrinsic reward)."""

    name = "curiosity"
    Config = CuriosityConfig

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.settings: CuriosityConfig = ctx.settings if ctx.settings is not None else CuriosityConfig()
        self._known = 0

    def tick(self, now_ns: int) -> list[Event]:
        names = self.ctx.memory.perception_names()
        new, self._known = names - self._known, max(names, self._known)
        if new <= 0:
            return []
        return [
            FeedbackGiven(
                t_ns=now_ns,
                reward_id=self.ctx.ids.next(),
                value=self.settings.reward * new,
                source="intrinsic",
                note=f"curiosity: {new} perception name(s) perceived for the first time",
            )
        ]
