"""A third-party engine: every ``every``-th tick it makes a one-call macro-action that prints ``greeting``."""

from __future__ import annotations

from dataclasses import dataclass

from recorders.events import Event, MacroActionCreated, MicroCall


@dataclass(frozen=True)
class MyConfig:
    """``[engines.my-engine]``."""

    greeting: str = "hello"
    """What the printed text starts with."""
    every: int = 1
    """Make a macro-action every this many ticks."""


class MyEngine:
    name = "my-engine"
    Config = MyConfig

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self.settings: MyConfig = ctx.settings
        self.ticks = 0

    def tick(self, now_ns: int) -> list[Event]:
        self.ticks += 1
        if self.ticks % self.settings.every:
            return []
        call = MicroCall("function_0001", {"text": f"{self.settings.greeting} at {now_ns}"})
        return [MacroActionCreated(t_ns=now_ns, action_id=self.ctx.ids.next(), engine=self.name, calls=(call,))]


class NotAnEngine:
    """A class without a ``name``: refused even though the spec resolves."""
