"""What the video's text overlay says at a simulation instant, read from a run's events.

At time ``t`` (ns) the overlay shows: the simulated time; the engine whose macro-action is being
executed (the one whose micro-action started last, while that micro-action's time has not run
out; ``idle`` otherwise); that macro-action (id, size, first calls); the last reward (value,
source, when); the last Decision Engine cycle (number, outcome, best value). Everything comes
from the log's events, which a successful re-simulation has just reproduced exactly.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Any

from recorders.events import DecisionMade, Event, FeedbackGiven, MacroActionCreated, MicroActionExecuted

NS = 1_000_000_000


@dataclass(frozen=True)
class OverlayState:
    """The overlay's facts at one instant."""

    t_ns: int
    engine: str
    action: str
    reward: str
    decision: str

    def columns(self) -> tuple[str, str]:
        """``(labels, values)``: the two newline-joined columns MuJoCo's ``mjr_overlay`` draws."""
        labels = ("time", "engine", "action", "reward", "decision")
        values = (f"{self.t_ns / NS:7.2f} s", self.engine, self.action, self.reward, self.decision)
        return "\n".join(labels), "\n".join(values)


def describe_action(event: MacroActionCreated, limit: int = 2, width: int = 34) -> str:
    """``#12 x3: 0002 RArmShy, 0007 LArmElx, ...`` — a macro-action in one short line (at most ``width`` characters)."""
    parts = []
    for call in event.calls[:limit]:
        short = call.function.removeprefix("function_")
        motor = call.params.get("motor") or call.params.get("sensor")
        parts.append(f"{short} {motor}" if isinstance(motor, str) else short)
    more = ", ..." if len(event.calls) > limit else ""
    text = f"#{event.action_id} x{len(event.calls)}: {', '.join(parts)}{more}"
    return text if len(text) <= width else text[: width - 3] + "..."


class OverlayTrack:
    """Answers :meth:`at` for any instant of one run (events in log order, ``micro_seconds`` per call)."""

    def __init__(self, events: list[Event], micro_seconds: float) -> None:
        self._micro_ns = round(micro_seconds * NS)
        self._actions: dict[int, MacroActionCreated] = {}
        self._micro: list[MicroActionExecuted] = []
        self._rewards: list[FeedbackGiven] = []
        self._decisions: list[DecisionMade] = []
        for event in events:
            if isinstance(event, MacroActionCreated):
                self._actions[event.action_id] = event
            elif isinstance(event, MicroActionExecuted):
                self._micro.append(event)
            elif isinstance(event, FeedbackGiven):
                self._rewards.append(event)
            elif isinstance(event, DecisionMade):
                self._decisions.append(event)
        self._micro_t = [e.t_ns for e in self._micro]
        self._reward_t = [e.t_ns for e in self._rewards]
        self._decision_t = [e.t_ns for e in self._decisions]

    @classmethod
    def from_header(cls, events: list[Event], header: Any) -> OverlayTrack:
        return cls(events, float(header.config["run"]["micro_action_seconds"]))

    def at(self, t_ns: int) -> OverlayState:
        engine, action = "idle", "-"
        micro = _last(self._micro, self._micro_t, t_ns)
        if micro is not None:
            extra = micro.params.get("seconds", 0.0) if micro.function == "function_0004" else 0.0
            busy_until = micro.t_ns + self._micro_ns + round(float(extra) * NS)
            created = self._actions.get(micro.action_id)
            if created is not None and t_ns < busy_until:
                engine = created.engine
                action = describe_action(created)
        reward = "-"
        last = _last(self._rewards, self._reward_t, t_ns)
        if last is not None:
            reward = f"{last.value:+g} ({last.source}) at {last.t_ns / NS:.2f} s"
        decision = "-"
        made = _last(self._decisions, self._decision_t, t_ns)
        if made is not None:
            best = "" if made.best_value is None else f", best {made.best_value:+.2f}"
            decision = f"cycle {made.cycle}: {made.outcome}{best}"
        return OverlayState(t_ns, engine, action, reward, decision)


def _last(items: list[Any], times: list[int], t_ns: int) -> Any:
    """The last of ``items`` (sorted by ``times``) at or before ``t_ns``, or None."""
    i = bisect.bisect_right(times, t_ns)
    return items[i - 1] if i > 0 else None
