"""What a run did, counted by the agent loop for the progress bar and the summary."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from recorders.events import DecisionMade, Event, FeedbackGiven, InputRejected, MacroActionCreated, MicroActionExecuted


@dataclass
class AgentStats:
    """What a run did, for the progress bar and the summary."""

    events: int = 0
    sim_ns: int = 0
    cycles: int = 0
    outcomes: Counter = field(default_factory=Counter)
    actions_by_engine: Counter = field(default_factory=Counter)
    feedback_by_source: Counter = field(default_factory=Counter)
    reward_sum: float = 0.0
    pain: int = 0
    micro_actions: int = 0
    drifts: int = 0
    plan_steps_done: int = 0
    rejected_inputs: int = 0
    skipped_ticks: Counter = field(default_factory=Counter)
    ended: str = ""

    def count(self, event: Event) -> None:
        """Count one event the run produced (the header and ``RunEnded`` included)."""
        self.events += 1
        if isinstance(event, MacroActionCreated):
            self.actions_by_engine[event.engine] += 1
        elif isinstance(event, FeedbackGiven):
            self.feedback_by_source[event.source] += 1
            self.reward_sum += event.value
        elif isinstance(event, MicroActionExecuted):
            self.micro_actions += 1
            self.pain += int(event.pain)
        elif isinstance(event, DecisionMade):
            self.cycles += 1
            self.outcomes[event.outcome] += 1
        elif isinstance(event, InputRejected):
            self.rejected_inputs += event.count

    @property
    def decisions_taken(self) -> int:
        return self.outcomes.get("decide", 0)

    @property
    def fallbacks(self) -> int:
        return self.cycles - self.decisions_taken

    @property
    def rewards(self) -> int:
        return sum(self.feedback_by_source.values())

    def engines_acted(self) -> set[str]:
        """Engines that produced at least one event of their own."""
        acted = {name for name, n in self.actions_by_engine.items() if n}
        if self.rewards:
            acted.add("understanding")
        if self.cycles:
            acted.add("decision")
        return acted
