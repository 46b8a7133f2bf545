"""What an agent did in a run, from its log alone: which engine made its macro-actions, how many of
their micro-actions moved the arm, what the Decision Engine's cycles ended in, and whether the
shoulder was ever raised (the analysis of LEARNING.md's "why `thesis` is below `random`").

    .venv/bin/python -m mhbp.benchmark.anatomy LOG.mcap [LOG.mcap ...]

prints one block per log (plain text; ``--json`` prints one JSON object per log instead).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from recorders.events import (
    DecisionMade,
    Event,
    FeedbackGiven,
    JointStates,
    MacroActionCreated,
    MicroActionExecuted,
    TaskChecked,
)
from recorders.reader import read_events

MOVES = ("function_0002", "function_0007")
"""The micro-actions that move a joint (absolute and relative)."""
RAISED_SHX = -0.8
"""RArmShx at or below this (radians) puts the right hand above the head from every low pose."""


@dataclass
class Anatomy:
    """The counts of one run (see the module docstring)."""

    checks: int = 0
    held: int = 0
    macros: Counter = field(default_factory=Counter)
    """(engine, direction) → macro-actions."""
    moves: Counter = field(default_factory=Counter)
    """engine → micro-actions that moved a joint."""
    reads: Counter = field(default_factory=Counter)
    """engine → function_0005 readings."""
    joints_moved: dict[str, set[str]] = field(default_factory=dict)
    """engine → the joints its moves touched."""
    outcomes: Counter = field(default_factory=Counter)
    """Decision Engine cycles by outcome."""
    out_babbles_s: list[float] = field(default_factory=list)
    """Simulated seconds of every babbled 'out' (moving) macro-action."""
    first_reward_s: float | None = None
    first_decide_s: float | None = None
    shoulder_samples: int = 0
    shoulder_raised: int = 0
    """Joint-state samples (1 Hz) with RArmShx at or below :data:`RAISED_SHX`."""

    @property
    def time_on_task(self) -> float | None:
        return self.held / self.checks if self.checks else None

    def to_json(self) -> dict:
        return {
            "time_on_task": self.time_on_task, "checks": self.checks,
            "macros": {f"{e}/{d}": n for (e, d), n in sorted(self.macros.items())},
            "moves": dict(sorted(self.moves.items())), "reads": dict(sorted(self.reads.items())),
            "joints_moved": {e: sorted(j) for e, j in sorted(self.joints_moved.items())},
            "decision_outcomes": dict(sorted(self.outcomes.items())),
            "out_babbles": len(self.out_babbles_s), "first_out_babbles_s": self.out_babbles_s[:5],
            "first_reward_s": self.first_reward_s, "first_decide_s": self.first_decide_s,
            "shoulder_raised_share": self.shoulder_raised / self.shoulder_samples if self.shoulder_samples else None,
        }


def anatomy(events: Iterable[Event]) -> Anatomy:
    """Count what happened in ``events`` (a log's, in order)."""
    a = Anatomy()
    engine_of: dict[int, str] = {}
    for e in events:
        if isinstance(e, MacroActionCreated):
            engine_of[e.action_id] = e.engine
            a.macros[(e.engine, e.direction)] += 1
            if e.engine == "babbling" and e.direction == "out":
                a.out_babbles_s.append(e.t_ns / 1e9)
        elif isinstance(e, MicroActionExecuted):
            engine = engine_of.get(e.action_id, "?")
            if e.function in MOVES:
                a.moves[engine] += 1
                if e.joint:
                    a.joints_moved.setdefault(engine, set()).add(e.joint)
            elif e.function == "function_0005":
                a.reads[engine] += 1
        elif isinstance(e, DecisionMade):
            a.outcomes[e.outcome] += 1
            if e.outcome == "decide" and a.first_decide_s is None:
                a.first_decide_s = e.t_ns / 1e9
        elif isinstance(e, FeedbackGiven) and e.source == "task" and a.first_reward_s is None:
            a.first_reward_s = e.t_ns / 1e9
        elif isinstance(e, TaskChecked):
            a.checks += 1
            a.held += bool(e.holds)
        elif isinstance(e, JointStates) and "RArmShx" in e.positions:
            a.shoulder_samples += 1
            a.shoulder_raised += e.positions["RArmShx"] <= RAISED_SHX
    return a


def describe(name: str, a: Anatomy) -> str:
    """The block :func:`main` prints for one log."""
    tot = "–" if a.time_on_task is None else f"{a.time_on_task:.3f}"
    raised = "–" if not a.shoulder_samples else f"{a.shoulder_raised / a.shoulder_samples:.3f}"
    lines = [
        f"{name}: time on task {tot}; first task reward at {a.first_reward_s} s; first decision replayed at {a.first_decide_s} s",
        "  macro-actions: " + ", ".join(f"{e} {d} {n}" for (e, d), n in sorted(a.macros.items())),
        "  moves (function_0002/0007) by engine: " + ", ".join(f"{e} {n}" for e, n in sorted(a.moves.items()))
        + "; readings (function_0005): " + ", ".join(f"{e} {n}" for e, n in sorted(a.reads.items())),
        "  joints moved: " + "; ".join(f"{e}: {', '.join(sorted(j))}" for e, j in sorted(a.joints_moved.items())),
        f"  babbled moving macro-actions: {len(a.out_babbles_s)} (first at {', '.join(f'{t:g}' for t in a.out_babbles_s[:5])} s)",
        "  Decision Engine cycles: " + (", ".join(f"{o} {n}" for o, n in sorted(a.outcomes.items())) or "none"),
        f"  share of seconds with the shoulder raised (RArmShx <= {RAISED_SHX}): {raised}",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("logs", nargs="+", type=Path)
    parser.add_argument("--json", action="store_true", help="one JSON object per log")
    args = parser.parse_args(argv)
    for path in args.logs:
        events, _ = read_events(path)
        a = anatomy(events)
        print(json.dumps({"log": path.name, **a.to_json()}, sort_keys=True) if args.json else describe(path.name, a))
    return 0


if __name__ == "__main__":
    sys.exit(main())
