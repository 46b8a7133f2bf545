"""What the video's text overlay says at a simulation instant, read from a run's events.

At time ``t`` (ns) the overlay shows: the simulated time; the engine whose macro-action is being
executed (the one whose micro-action started last, while that micro-action's time has not run
out; ``idle`` otherwise); that macro-action (id, size, first calls); the last reward (value,
source, when); the last Decision Engine cycle (number, outcome, best value). Everything comes
from the log's events, which a successful re-simulation has just reproduced exactly.

A value too wide for the overlay is wrapped over several lines at its spaces (:func:`wrap_rows`,
with the font's real character widths), never cut; only a macro-action of very many calls ends,
after ``MAX_LINES`` lines, with how many calls are not shown (``+7 more``).
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from recorders.events import DecisionMade, Event, FeedbackGiven, MacroActionCreated, MicroActionExecuted

NS = 1_000_000_000
LABELS = ("time", "engine", "action", "reward", "decision")
MAX_LINES = 4
"""Most lines one overlay value is wrapped over; the last then says how much is left out."""


@dataclass(frozen=True)
class OverlayState:
    """The overlay's facts at one instant."""

    t_ns: int
    engine: str
    action: str
    reward: str
    decision: str

    @property
    def values(self) -> tuple[str, ...]:
        """The value of each of :data:`LABELS`, one line each (before wrapping)."""
        return (f"{self.t_ns / NS:7.2f} s", self.engine, self.action, self.reward, self.decision)

    def columns(self) -> tuple[str, str]:
        """``(labels, values)``: the two newline-joined columns MuJoCo's ``mjr_overlay`` draws, unwrapped."""
        return "\n".join(LABELS), "\n".join(self.values)


def describe_action(event: MacroActionCreated) -> str:
    """``#12 x3: 0002 RArmShy, 0007 LArmElx, 0004`` — a macro-action with every call (function
    number and motor or sensor)."""
    parts = []
    for call in event.calls:
        short = call.function.removeprefix("function_")
        motor = call.params.get("motor") or call.params.get("sensor")
        parts.append(f"{short} {motor}" if isinstance(motor, str) else short)
    return f"#{event.action_id} x{len(event.calls)}: {', '.join(parts)}"


def text_width(char_widths: Sequence[int]) -> Callable[[str], int]:
    """The pixel width of a line in a font of ``char_widths`` (index = ASCII code; others as ``?``)."""
    fallback = char_widths[ord("?")]
    return lambda text: sum(char_widths[ord(c)] if ord(c) < len(char_widths) else fallback for c in text)


def _fill(units: list[str], max_px: int, width: Callable[[str], int]) -> list[str]:
    """``units`` joined into consecutive lines whose visible part is at most ``max_px`` wide (a unit
    that does not fit on a line of its own is left on one, for the caller to cut)."""
    lines: list[str] = []
    current = ""
    for unit in units:
        if current and width((current + unit).rstrip()) > max_px:
            lines.append(current)
            current = ""
        current += unit
    lines.append(current)
    return lines


def _pieces(text: str, max_px: int, width: Callable[[str], int]) -> list[str]:
    """``text`` cut into consecutive lines (trailing spaces kept, so they join back to ``text``) at
    most ``max_px`` wide: after its commas where it can, else at spaces, else inside a word."""
    out: list[str] = []
    for line in _fill(re.findall(r"[^,]*,\s*|[^,]+$", text) or [text], max_px, width):
        if width(line.rstrip()) <= max_px:
            out.append(line)
            continue
        for part in _fill(re.findall(r"\S+\s*", line) or [line], max_px, width):
            while len(part.rstrip()) > 1 and width(part.rstrip()) > max_px:
                cut = max([n for n in range(1, len(part)) if width(part[:n]) <= max_px] or [1])
                out.append(part[:cut])
                part = part[cut:]
            out.append(part)
    return out


def wrap(value: str, max_px: int, width: Callable[[str], int], max_lines: int = MAX_LINES) -> list[str]:
    """``value`` over as many lines as it needs, each at most ``max_px`` wide (see :func:`_pieces`).
    Beyond ``max_lines`` lines the last shown line ends at a comma and says how many of the
    comma-separated items are left out: ``0007 LArmElx, +5 more``."""
    lines = _pieces(value, max_px, width)
    if len(lines) <= max_lines:
        return [line.rstrip() for line in lines]
    kept = lines[:max_lines]
    while True:
        line = kept[-1].rstrip()
        left = value[len("".join(kept)):].count(",") + 1
        note = f"{line} +{left} more" if line else f"+{left} more"
        if not line or (line.endswith(",") and width(note) <= max_px):
            return [k.rstrip() for k in kept[:-1]] + [note]
        kept[-1] = re.sub(r"\S+\s*$", "", kept[-1])  # give the line's last word back to the rest


def wrap_rows(labels: Sequence[str], values: Sequence[str], max_px: int,
              width: Callable[[str], int]) -> tuple[str, str]:
    """The overlay's two newline-joined columns with every value wrapped to ``max_px`` pixels; a
    value's continuation lines have an empty label, so the columns stay aligned."""
    out_labels: list[str] = []
    out_values: list[str] = []
    for label, value in zip(labels, values, strict=True):
        lines = wrap(value, max_px, width)
        out_labels += [label] + [""] * (len(lines) - 1)
        out_values += lines
    return "\n".join(out_labels), "\n".join(out_values)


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
