"""What the thesis reports for each experiment, as a check over a run's events.

One :class:`Claim` per experiment (``CLAIMS``): the thesis's own words, the check in plain words,
and a predicate over the run's events (:class:`RunEvents`, read from the log; no database). A
predicate returns a :class:`Verdict`: whether the run shows what the thesis reported, and the
evidence (the counts it looked at). ``mhbp verify-thesis`` and ``mhbp report`` print them.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

from recorders.events import (
    DecisionMade,
    Event,
    FeedbackGiven,
    MacroActionCreated,
    MicroActionExecuted,
    PerceptionRecorded,
    RunEnded,
    RunStarted,
    StateCreated,
)

RIGHT_ARM = frozenset({"RArmUsy", "RArmShx", "RArmEly", "RArmElx", "RArmUwy", "RArmMwx"})
"""Experiment 10's motors (``micro_actions.out_motors``)."""


@dataclass
class RunEvents:
    """The events of one run a claim looks at, sorted by kind."""

    header: RunStarted
    decisions: list[DecisionMade] = field(default_factory=list)
    micro: list[MicroActionExecuted] = field(default_factory=list)
    feedback: list[FeedbackGiven] = field(default_factory=list)
    macros: list[MacroActionCreated] = field(default_factory=list)
    states: list[StateCreated] = field(default_factory=list)
    perceptions: list[PerceptionRecorded] = field(default_factory=list)
    end_ns: int = 0

    @classmethod
    def of(cls, events: Iterable[Event]) -> RunEvents:
        """Sort a run's events (the first one must be its ``RunStarted`` header)."""
        it = iter(events)
        header = next(it, None)
        if not isinstance(header, RunStarted):
            from mhbp.errors import LogError  # deferred: only on a bad log

            raise LogError("the run's first event is not its header (run_started)")
        run = cls(header=header)
        lists: dict[type, list] = {
            DecisionMade: run.decisions, MicroActionExecuted: run.micro, FeedbackGiven: run.feedback,
            MacroActionCreated: run.macros, StateCreated: run.states, PerceptionRecorded: run.perceptions,
        }
        for event in it:
            target = lists.get(type(event))
            if target is not None:
                target.append(event)
            run.end_ns = max(run.end_ns, event.t_ns)
            if isinstance(event, RunEnded):
                run.end_ns = event.t_ns
        return run

    @property
    def config(self) -> dict:
        return self.header.config

    def threshold(self) -> float:
        """The value a path had to beat in this run (``decision.threshold_reading``)."""
        from mhbp.config.engine_tables import upgrade_header_config  # deferred: config loads the engine registry
        from mhbp.engines.paths import threshold  # deferred: the engines package only for this value

        d = upgrade_header_config(dict(self.config)).get("decision", {})
        return threshold(float(d.get("cost_of_doing_nothing", -1.0)), str(d.get("threshold_reading", "prose")))

    def decided(self) -> list[DecisionMade]:
        return [d for d in self.decisions if d.outcome == "decide"]

    def tutor_looks(self) -> int:
        """How often the scripted tutor looked at the body (once per ``tutor.interval_seconds``)."""
        tutor = self.config.get("tutor", {})
        interval = float(tutor.get("interval_seconds", 1.0))
        if tutor.get("kind") != "scripted" or interval <= 0:
            return 0
        return int(self.end_ns // round(interval * 1e9))


@dataclass(frozen=True)
class Verdict:
    holds: bool
    evidence: str

    @property
    def mark(self) -> str:
        return "✔" if self.holds else "✘"


@dataclass(frozen=True)
class Claim:
    experiment: str
    thesis: str
    """The thesis's words (chapter 4) for the result."""
    check: str
    """What the predicate checks, in plain words."""
    predicate: Callable[[RunEvents], Verdict]


def _engines(run: RunEvents) -> Counter:
    return Counter(m.engine for m in run.macros)


def _baseline(run: RunEvents) -> Verdict:
    made = _engines(run)
    ok = made["babbling"] > 0 and made["brainstorm"] > 0 and len(run.decisions) > 0 and len(run.micro) > 0
    return Verdict(ok, f"{made['babbling']} babbled, {made['brainstorm']} brainstormed macro-actions, "
                       f"{len(run.decisions)} Decision cycles, {len(run.micro)} micro-actions")


def _exp01(run: RunEvents) -> Verdict:
    f6 = sum(1 for m in run.micro if m.function == "function_0006")
    longest = max((len(m.calls) for m in run.macros), default=0)
    return Verdict(f6 == 0 and longest >= 2 and len(run.micro) > 0,
                   f"function_0006 ran {f6} times; longest macro-action {longest} calls; {len(run.micro)} micro-actions")


def _exp02(run: RunEvents) -> Verdict:
    undecided = [d for d in run.decisions if d.outcome != "decide"]
    explored = Counter(d.outcome for d in undecided)
    ok = bool(undecided) and set(explored) <= {"babble", "brainstorm"} and explored["babble"] > 0 \
        and explored["brainstorm"] > 0
    return Verdict(ok, f"{len(undecided)} undecided cycles: " + (", ".join(f"{k} {v}" for k, v in sorted(explored.items())) or "none"))


def _halves(run: RunEvents) -> tuple[int, int]:
    half = run.end_ns // 2
    explored = [m for m in run.macros if m.engine in ("babbling", "brainstorm")]
    return sum(1 for m in explored if m.t_ns < half), sum(1 for m in explored if m.t_ns >= half)


def _exp03(run: RunEvents) -> Verdict:
    first, second = _halves(run)
    cost = float(run.config.get("decision", {}).get("cost_per_step", 0.0))
    return Verdict(cost > 0 and first > 0 and second > 0,
                   f"cost per path step {cost:g}; exploring macro-actions {first} in the first half, {second} in the second")


def _exp04(run: RunEvents) -> Verdict:
    none = sum(1 for d in run.decisions if not d.similar_states)
    decided = len(run.decided())
    ok = bool(run.decisions) and 2 * none > len(run.decisions) and decided == 0
    return Verdict(ok, f"no similar state in {none} of {len(run.decisions)} cycles; {decided} decided")


def _exp05(run: RunEvents) -> Verdict:
    similar = sum(1 for d in run.decisions if d.similar_states)
    paths = sum(len(d.candidates) for d in run.decisions)
    decided = len(run.decided())
    return Verdict(similar > 0 and paths == 0 and decided == 0,
                   f"similar states in {similar} of {len(run.decisions)} cycles; {paths} candidate paths; {decided} decided")


def _exp06(run: RunEvents) -> Verdict:
    from projections.base import graph_options  # deferred: only experiment 6's check needs it

    rel, created, generic = graph_options(run.config, "run header")
    created_n = sum(1 for p in run.perceptions if p.action_id is not None)
    chain = len(run.states) + len(run.feedback)
    ok = rel == "SpecificSEQUENCE" and created and generic and created_n > 0 and chain >= 2 and bool(run.macros)
    return Verdict(ok, f"{rel} between {chain} States/Rewards; CREATED {'on' if created else 'off'} "
                       f"({created_n} perceptions of an action); GenericSEQUENCE {'on' if generic else 'off'}")


def _exp07(run: RunEvents) -> Verdict:
    pain = sum(1 for f in run.feedback if f.source == "pain")
    return Verdict(pain > 0, f"{pain} pain Reward nodes (of {sum(1 for m in run.micro if m.pain)} painful moves)")


def _exp08(run: RunEvents) -> Verdict:
    limit = run.threshold()
    similar = sum(1 for d in run.decisions if d.similar_states)
    values = [c.value for d in run.decisions for c in d.candidates]
    decided = len(run.decided())
    ok = similar > 0 and bool(values) and max(values) <= limit and decided == 0
    best = f"{max(values):+.2f}" if values else "–"
    return Verdict(ok, f"similar states in {similar} of {len(run.decisions)} cycles; {len(values)} paths, "
                       f"best {best} vs pathsMaxValue {limit:+g}; {decided} decided")


def _exp09(run: RunEvents) -> Verdict:
    decided = run.decided()
    chosen = [d.candidates[d.chosen].value for d in decided if d.chosen is not None]
    positive = sum(1 for v in chosen if v > 0)
    ok = bool(decided) and positive == len(decided)
    low = f", lowest {min(chosen):+.2f}" if chosen else ""
    return Verdict(ok, f"{len(decided)} of {len(run.decisions)} cycles decided, {positive} on positive paths{low}")


def _exp10(run: RunEvents) -> Verdict:
    moved = Counter(m.joint for m in run.micro if m.direction == "out" and m.joint is not None)
    others = sorted(j for j in moved if j not in RIGHT_ARM)
    ok = bool(moved) and not others
    return Verdict(ok, f"{sum(moved.values())} moves of {len(moved)} motors"
                       + (f"; not right arm: {', '.join(others)}" if others else ", all right arm"))


def _exp11(run: RunEvents) -> Verdict:
    looks = run.tutor_looks()
    rewards = sum(1 for f in run.feedback if f.source == "tutor" and f.value > 0)
    decided = len(run.decided())
    ok = 0 < rewards < looks and decided > 0
    return Verdict(ok, f"tutor rewarded {rewards} of {looks} looks; {decided} of {len(run.decisions)} cycles decided")


CLAIMS: dict[str, Claim] = {c.experiment: c for c in (
    Claim("baseline", "the baseline the eleven experiments start from (table 13)",
          "babbling and brainstorming create macro-actions, the Decision Engine cycles", _baseline),
    Claim("experiment-01", "The agent gets to more complex movements.",
          "function_0006 never runs; macro-actions of several calls are executed", _exp01),
    Claim("experiment-02", "whenever the Decision Engine can't make a decision it will resort to Babbling and Brainstorming",
          "every undecided cycle babbles or brainstorms, and both happen", _exp02),
    Claim("experiment-03", "It gradually builds macro-actions ... discounted rewards in a very simple way",
          "a cost per path step is set; exploring macro-actions are built in both halves of the run", _exp03),
    Claim("experiment-04", "The Decision Engine is not able to find past states similar to the current state (Figure 43).",
          "no similar state in most cycles; no decision", _exp04),
    Claim("experiment-05", "no path (policy) was found - CANNOT DECIDE based on experience (Figure 44)",
          "similar states found, no candidate path, no decision", _exp05),
    Claim("experiment-06", "Creating relationships ... CREATED ... GenericSEQUENCE ... Renaming ... to SpecificSEQUENCE",
          "SpecificSEQUENCE, CREATED and GenericSEQUENCE present in the projection", _exp06),
    Claim("experiment-07", "Figure 47: Neo4j database with \"Pain\" \"Reward\" nodes.",
          "pain Reward nodes present", _exp07),
    Claim("experiment-08", "All the policies found during this experiment have negative values, not allowing the system "
          "to make a decision (Figure 48)",
          "similar states and candidate paths found, every path <= pathsMaxValue, no decision", _exp08),
    Claim("experiment-09", "the Decision Engine is now able to find paths with positive values (Figure 49)",
          "decisions taken, every one on a positive path", _exp09),
    Claim("experiment-10", "the agent performs movements only with its right arm",
          "only right-arm motors are moved", _exp10),
    Claim("experiment-11", "as a tutor give it a Reward signal sometimes when the Atlas robot has the arm over its head",
          "tutor rewards on some but not all of its looks; decisions taken", _exp11),
)}
"""Experiment name → its claim, in thesis order."""


def claim_for(experiment: str) -> Claim | None:
    return CLAIMS.get(experiment)


def verdict(run: RunEvents) -> Verdict | None:
    """The run's verdict against its experiment's claim (None when the thesis has no claim for it)."""
    claim = claim_for(run.header.experiment)
    return None if claim is None else claim.predicate(run)


def verdict_of_log(path: Path) -> tuple[RunEvents, Verdict | None]:
    """Read a log and judge it (a truncated log is judged on the events it has)."""
    from recorders.reader import open_log  # deferred: only when reading a log file

    run = RunEvents.of(open_log(path).events())
    return run, verdict(run)
