"""Small hand-made runs for the report tests: a seeded stream of events with known counts."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mhbp.config.experiments import load_config
from recorders.events import (
    CandidatePath,
    DecisionMade,
    Event,
    FeedbackGiven,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
    PerceptionRecorded,
    RunEnded,
    RunStarted,
    StateCreated,
)

SECOND = 1_000_000_000
OUTCOME_CHOICES = ("decide", "brainstorm", "babble", "perceive", "nothing")


def run_events(experiment: str, seed: int, cycles: int) -> list[Event]:
    """Header, then per simulated second: a macro-action with two micro-actions (pain or not), a
    perception, sometimes feedback, a State and a DecisionMade with random candidates."""
    rng = np.random.default_rng(seed)
    config = load_config(experiment)
    events: list[Event] = [
        RunStarted(t_ns=0, run_id=f"{experiment}-s{seed}", experiment=experiment, seed=seed,
                   config=config.to_dict(), body_name="atlas", body_sha256="0" * 64, versions={"mhbp": "test"})
    ]
    next_id = 1
    for cycle in range(cycles):
        t = cycle * SECOND + 100_000_000
        action = next_id
        next_id += 1
        calls = (MicroCall("function_0002", {"name": "RArmEly", "position": 1.0}),
                 MicroCall("function_0005", {"name": "RArmEly"}))
        events.append(MacroActionCreated(t_ns=t, action_id=action, engine="babbling", calls=calls, direction="mixed"))
        for index in range(2):
            pain = bool(rng.random() < 0.3) and index == 0
            events.append(MicroActionExecuted(t_ns=t + index * 1000, action_id=action, index=index,
                                              function=calls[index].function, params=dict(calls[index].params),
                                              direction="out" if index == 0 else "in", joint="RArmEly",
                                              commanded=1.0, applied=0.9 if pain else 1.0, pain=pain))
            if pain and config.pain.recorded:
                events.append(FeedbackGiven(t_ns=t + index * 1000 + 1, reward_id=next_id, value=config.pain.penalty,
                                            source="pain", action_id=action))
                next_id += 1
        events.append(PerceptionRecorded(t_ns=t + 5000, perception_id=next_id, name="RArmEly",
                                         value=float(rng.uniform(-1, 1)), action_id=action))
        perception = next_id
        next_id += 1
        if rng.random() < 0.4:
            value = config.tutor.reward if rng.random() < 0.7 else config.tutor.penalty
            events.append(FeedbackGiven(t_ns=t + 6000, reward_id=next_id, value=value, source="tutor", note="test"))
            next_id += 1
        if config.pain.painless_reward > 0 and rng.random() < 0.5:
            events.append(FeedbackGiven(t_ns=t + 7000, reward_id=next_id, value=config.pain.painless_reward,
                                        source="painless", action_id=action))
            next_id += 1
        state = next_id
        next_id += 1
        t_state = cycle * SECOND + 500_000_000
        events.append(StateCreated(t_ns=t_state, state_id=state, perception_ids=(perception,),
                                   values={"RArmEly": 0.1}, action_ids=(action,)))
        n_similar = int(rng.integers(0, 4))
        similar = tuple(int(s) for s in rng.integers(1, max(state, 2), size=n_similar))
        candidates = tuple(
            CandidatePath(start_state=similar[0], node_ids=(similar[0], state), rewards=(1.0,), steps=k + 1,
                          value=float(np.round(rng.normal(0.0, 3.0), 3)), action_ids=(action,))
            for k in range(int(rng.integers(0, 3)) if similar else 0)
        )
        best = max((c.value for c in candidates), default=None)
        outcome = str(rng.choice(OUTCOME_CHOICES))
        events.append(DecisionMade(t_ns=t_state, cycle=cycle, state_id=state, similar_states=similar,
                                   candidates=candidates, chosen=0 if (outcome == "decide" and candidates) else None,
                                   best_value=best, outcome=outcome, reason="test"))
    events.append(RunEnded(t_ns=cycles * SECOND, reason="completed"))
    return events


def write_log(path: Path, events: list[Event]) -> Path:
    """Write ``events`` (header first) with the real log writer."""
    from recorders.writer import LogWriter

    header, *rest = events
    ended = rest[-1] if isinstance(rest[-1], RunEnded) else None
    with LogWriter(path, header) as writer:  # type: ignore[arg-type]
        for event in rest[:-1] if ended else rest:
            writer.write(event)
        writer.close(ended)
    return path
