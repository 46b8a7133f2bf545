"""A log's Decision Engine cycles, printed in the style of the thesis's figs. 43, 44, 48 and 49.

The thesis printed wall-clock timestamps; here every line carries the simulation time of the
event (``t=12.500s``), so the same log always prints the same text.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

from recorders.events import DecisionMade, Event, MacroActionCreated, StateCreated

PREFIX = "DecisionEngine"

_FALLBACK_LINES = {
    "brainstorm": "Created Brainstorm action",
    "babble": "no actions to brainstorm or time to Babble. Lets do some babbling",
    "perceive": "perceiving more: babbling 'in' (perception) micro-actions to extend the search for similar states",
    "nothing": "doing nothing (no exploration configured when undecided)",
    "drift": "the state differs too much from the expected one (differTooMuch) - restarting the cycle",
}


def sim_time(t_ns: int) -> str:
    """``t=12.500s``: simulation time with millisecond resolution, computed on integers."""
    sign = "-" if t_ns < 0 else ""
    t = abs(t_ns)
    return f"t={sign}{t // 1_000_000_000}.{(t % 1_000_000_000) // 1_000_000:03d}s"


def line(t_ns: int, text: str) -> str:
    return f"{sim_time(t_ns)} - {PREFIX} - {text}"


def cycle_lines(decision: DecisionMade, state: StateCreated | None = None) -> list[str]:
    """The lines of one cycle, up to and including its outcome (thesis order: paths per similar
    state, then the number of paths of that state, then the number of similar states)."""
    t = decision.t_ns
    out = [line(t, f"Created a new State node with id={decision.state_id}")]
    if state is not None and state.state_id == decision.state_id:
        out.append(line(t, f"current state: {len(state.values)} perception names from {len(state.perception_ids)} readings"))
    for number, start in enumerate(decision.similar_states, start=1):
        paths = [c for c in decision.candidates if c.start_state == start]
        for k, path in enumerate(paths, start=1):
            out.append(line(t, f"processed path number {k} starting in state {start}; path(policy)Value = {path.value!r}"))
        out.append(line(t, f"state {number} - number of paths found:{len(paths)}"))
    out.append(line(t, f"number of similar states found:{len(decision.similar_states)}"))
    out.append(line(t, decision.reason))
    if decision.outcome != "decide":
        out.append(line(t, _FALLBACK_LINES.get(decision.outcome, f"outcome: {decision.outcome}")))
    return out


@dataclass
class Summary:
    cycles: int = 0
    outcomes: dict[str, int] = field(default_factory=dict)
    replayed: int = 0

    def text(self) -> str:
        parts = ", ".join(f"{k} {v}" for k, v in sorted(self.outcomes.items())) or "none"
        return f"{self.cycles} Decision Engine cycle(s): {parts}; {self.replayed} macro-action(s) replayed by decisions"


def decision_lines(events: Iterable[Event], cycles: int | None = None, summary: Summary | None = None) -> Iterator[str]:
    """Every printed line of the log's Decision Engine cycles (at most ``cycles`` of them)."""
    summary = summary if summary is not None else Summary()
    states: dict[int, StateCreated] = {}
    printing = False
    for event in events:
        if isinstance(event, StateCreated):
            states[event.state_id] = event
        elif isinstance(event, DecisionMade):
            if cycles is not None and summary.cycles >= cycles:
                printing = False
                break
            summary.cycles += 1
            summary.outcomes[event.outcome] = summary.outcomes.get(event.outcome, 0) + 1
            printing = True
            yield from cycle_lines(event, states.pop(event.state_id, None))
            states.clear()
        elif isinstance(event, MacroActionCreated) and event.engine == "decision" and printing:
            summary.replayed += 1
            parent = f" (replays {', '.join(map(str, event.parents))})" if event.parents else ""
            yield line(event.t_ns, f"Created DecisionEngine action with id={event.action_id}{parent}")
