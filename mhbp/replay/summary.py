"""The summary ``mhbp replay`` prints: pure counting over a run's events."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field

from recorders.events import DecisionMade, Event, FeedbackGiven, MacroActionCreated, MicroActionExecuted

_OUTCOME_WORDS = (("decide", "decided"), ("brainstorm", "brainstormed"), ("babble", "babbled"), ("perceive", "perceived"))


@dataclass
class RunSummary:
    """What a run did, counted from its events."""

    events: int = 0
    end_ns: int = 0
    cycles: int = 0
    outcomes: Counter = field(default_factory=Counter)
    similar_total: int = 0
    similar_max: int = 0
    cycles_with_similar: int = 0
    best_values: list[float] = field(default_factory=list)
    actions_by_engine: Counter = field(default_factory=Counter)
    feedback_by_source: Counter = field(default_factory=Counter)
    reward_sum: float = 0.0
    pain_felt: int = 0
    """Clipped moves (``MicroActionExecuted.pain``), recorded as Rewards or not."""

    def add(self, event: Event) -> None:
        self.events += 1
        self.end_ns = max(self.end_ns, event.t_ns)
        if isinstance(event, DecisionMade):
            self.cycles += 1
            self.outcomes[event.outcome] += 1
            n = len(event.similar_states)
            self.similar_total += n
            self.similar_max = max(self.similar_max, n)
            self.cycles_with_similar += int(n > 0)
            if event.best_value is not None:
                self.best_values.append(float(event.best_value))
        elif isinstance(event, FeedbackGiven):
            self.feedback_by_source[event.source] += 1
            self.reward_sum += event.value
        elif isinstance(event, MicroActionExecuted):
            self.pain_felt += int(event.pain)
        elif isinstance(event, MacroActionCreated):
            self.actions_by_engine[event.engine] += 1

    def lines(self) -> list[str]:
        """The summary for people, one topic per line."""
        outcomes = "; ".join(f"{word} {self.outcomes.get(key, 0)}" for key, word in _OUTCOME_WORDS)
        others = ", ".join(f"{k} {v}" for k, v in sorted(self.outcomes.items()) if k not in dict(_OUTCOME_WORDS))
        mean = self.similar_total / self.cycles if self.cycles else 0.0
        best = self.best_values
        best_text = (
            f"{len(best)} cycle(s) with a path: max {max(best):+.3f}, mean {sum(best) / len(best):+.3f}, last {best[-1]:+.3f}"
            if best
            else "no cycle found a path to a reward"
        )
        feedback = ", ".join(f"{k} {v}" for k, v in sorted(self.feedback_by_source.items())) or "none"
        actions = ", ".join(f"{k} {v}" for k, v in sorted(self.actions_by_engine.items())) or "none"
        return [
            f"events        {self.events} over {self.end_ns / 1e9:.3f} s of simulation",
            f"cycles        {self.cycles}: {outcomes}" + (f"; {others}" if others else ""),
            f"similar       {self.similar_total} similar state(s) found in all, mean {mean:.2f} per cycle, "
            f"max {self.similar_max}, {self.cycles_with_similar} cycle(s) with any",
            f"best paths    {best_text}",
            f"actions       {actions}",
            f"rewards       {sum(self.feedback_by_source.values())} ({feedback}), sum {self.reward_sum:+.2f}",
            f"pain          {self.pain_felt} clipped move(s), {self.feedback_by_source.get('pain', 0)} recorded as penalties",
        ]


def summarize(events: Iterable[Event]) -> RunSummary:
    summary = RunSummary()
    for event in events:
        summary.add(event)
    return summary
