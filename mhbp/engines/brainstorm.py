"""Brainstorm Engine (thesis 3.3.4, figs. 33–34, table 13).

Picks two different macro-actions from memory at random (read from the episode memory in id order, so
the pick depends only on the seed), keeps each element of the first with probability 1/2 and at
most one element of the second (fig. 33), then nudges every numeric parameter by
``(randint(0,1) - 0.5) * 2 * brainstorm.nudge`` (fig. 34: ±0.5). The new macro-action's parents
are both ids. With fewer than two macro-actions in memory it makes nothing.
"""

from __future__ import annotations

from typing import Any

from mhbp.actions.macro import direction_of
from mhbp.engines.base import EngineContext
from mhbp.errors import GraphError, MicroActionError
from recorders.events import Event, MacroActionCreated, MicroCall


class BrainstormEngine:
    """Combines and nudges macro-actions already in memory."""

    name = "brainstorm"

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.config = ctx.config
        self.invalid = 0
        """Combinations the controller refused to validate (none made)."""

    def memory_size(self, direction: str | None = None) -> int:
        """Macro-actions in the run's memory (synced first); only ``direction`` ones when given."""
        return self.ctx.memory.action_count(direction)

    def brainstorm(self, now_ns: int, direction: str | None = None) -> list[Event]:
        """One brainstormed macro-action as ``[MacroActionCreated]``, or ``[]``.

        ``direction="out"`` combines only ``out`` macro-actions (exploring movement in the in/out
        mode of experiment 7, where perceiving is the ``in`` babble's job)."""
        count = self.memory_size(direction)
        if count < 2:
            return []
        rng = self.ctx.rng
        first = int(rng.integers(count))
        second = int(rng.integers(count - 1))
        if second >= first:
            second += 1
        id_a, calls_a = self._action_at(first, direction)
        id_b, calls_b = self._action_at(second, direction)
        calls = combine(calls_a, calls_b, rng)
        if not calls:  # fig. 33 can keep nothing: keep one element of the two instead
            pool = calls_a + calls_b
            calls = [pool[int(rng.integers(len(pool)))]] if pool else []
        enabled = set(self.config.micro_actions.enabled)
        calls = [nudge(c, rng, self.config.brainstorm.nudge) for c in calls if c.function in enabled]
        calls = calls[: max(1, self.config.brainstorm.max_size)]
        if not calls:
            return []
        try:
            self.ctx.body.validate(calls)
        except MicroActionError:
            self.invalid += 1
            return []
        return [
            MacroActionCreated(
                t_ns=now_ns,
                action_id=self.ctx.ids.next(),
                engine=self.name,
                calls=tuple(calls),
                parents=(id_a, id_b),
                direction=direction_of(calls),
            )
        ]

    def _action_at(self, offset: int, direction: str | None = None) -> tuple[int, list[MicroCall]]:
        action = self.ctx.memory.action_at(offset, direction)
        if action is None:
            raise GraphError(f"brainstorm: no Action at offset {offset} of run {self.ctx.memory.run_id}")
        return action.id, list(action.calls)


def combine(calls_a: list[MicroCall], calls_b: list[MicroCall], rng: Any) -> list[MicroCall]:
    """Fig. 33: each call of ``a`` with probability 1/2, then the first call of ``b`` that wins a coin."""
    out = [c for c in calls_a if int(rng.integers(0, 2)) == 1]
    for call in calls_b:
        if int(rng.integers(0, 2)) == 1:
            out.append(call)
            break
    return out


def nudge(call: MicroCall, rng: Any, size: float) -> MicroCall:
    """Fig. 34: each numeric parameter moves by ``(randint(0,1) - 0.5) * 2 * size``; others stay.

    Parameters are visited in sorted name order, so the draws do not depend on dict order.
    Booleans, strings and random specs (``{"random": …}``) are left alone."""
    params = dict(call.params)
    for key in sorted(params):
        value = params[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        step = (int(rng.integers(0, 2)) - 0.5) * 2.0 * size
        params[key] = float(value) + step
    return MicroCall(function=call.function, params=params, enabled=call.enabled)
