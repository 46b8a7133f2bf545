"""A seeded synthetic event stream shaped like a recording, for tests and the benchmark.

It is generated lazily (constant memory), uses only a numpy ``Generator`` seeded from ``seed``, and
mixes the event kinds roughly as a real run does: macro-actions with their micro-actions and
perceptions, a State and a DecisionMade every simulated second, tutor and pain feedback, joint states.
``disorder`` is the chance that a Reward is logged late (its ``t_ns`` before the previous State's),
which exercises the chain's insert path.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
from recorders.events import (
    CandidatePath,
    DecisionMade,
    Event,
    FeedbackGiven,
    JointStates,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
    PerceptionRecorded,
    RunEnded,
    RunStarted,
    StateCreated,
)

from mhbp.config.model import RunConfig

MOTORS = ("RArmEly", "RArmElx", "RArmShx", "LArmEly", "LArmElx", "Neck", "RLegKny", "LLegKny")
STEP_NS = 250_000_000


def header(run_id: str, seed: int = 1, *, sequence_rel: str = "SEQUENCE", created_rel: bool = False,
           generic_sequence: bool = False, schema_version: int | None = None,
           config: dict[str, Any] | None = None) -> RunStarted:
    """A run header with the default config and the given graph options."""
    cfg = config if config is not None else RunConfig().to_dict()
    cfg = {**cfg, "graph": {"sequence_rel": sequence_rel, "created_rel": created_rel,
                            "generic_sequence": generic_sequence}}
    extra = {} if schema_version is None else {"schema_version": schema_version}
    return RunStarted(
        t_ns=0, run_id=run_id, experiment="synthetic", seed=seed, config=cfg, body_name="atlas",
        body_sha256="0" * 64, versions={"mhbp": "synthetic"}, **extra,
    )


def events(run_id: str, n_events: int, seed: int = 1, *, disorder: float = 0.0, ended: bool = True,
           **graph: Any) -> Iterator[Event]:
    """``n_events`` events (header first, ``RunEnded`` last when ``ended``), deterministic in ``seed``."""
    rng = np.random.default_rng(seed)
    yield header(run_id, seed, **graph)
    budget = n_events - 1 - (1 if ended else 0)
    next_id = 1
    t = 0
    last_state_t = 0
    next_state_t = 1_000_000_000
    cycle = 0
    recent: list[tuple[str, int, float]] = []
    out: list[Event] = []

    def emit(ev: Event) -> None:
        out.append(ev)

    while budget > 0:
        out.clear()
        action_id, next_id = next_id, next_id + 1
        n_calls = int(rng.integers(1, 5))
        calls = []
        for _ in range(n_calls):
            motor = MOTORS[int(rng.integers(len(MOTORS)))]
            if rng.random() < 0.4:
                calls.append(MicroCall("function_0005", {"motor": motor}))
            else:
                calls.append(MicroCall("function_0001", {"motor": motor, "position": round(float(rng.uniform(-2, 2)), 3)}))
        emit(MacroActionCreated(t_ns=t, action_id=action_id, engine=("babbling", "brainstorm")[int(rng.integers(2))],
                                calls=tuple(calls), parents=(), cost=0.0, direction="mixed"))
        for i, call in enumerate(calls):
            t += STEP_NS
            motor = call.params["motor"]
            if call.function == "function_0005":
                emit(MicroActionExecuted(t_ns=t, action_id=action_id, index=i, function=call.function,
                                         params=dict(call.params), direction="in", joint=motor))
                pid, next_id = next_id, next_id + 1
                value = float(rng.normal())
                emit(PerceptionRecorded(t_ns=t, perception_id=pid, name=motor, value=value, action_id=action_id))
                recent.append((motor, pid, value))
                recent = recent[-20:]
            else:
                pos = call.params["position"]
                pain = abs(pos) > 1.5
                emit(MicroActionExecuted(t_ns=t, action_id=action_id, index=i, function=call.function,
                                         params=dict(call.params), direction="out", joint=motor, commanded=pos,
                                         applied=max(-1.5, min(1.5, pos)), pain=pain))
                if pain:
                    rid, next_id = next_id, next_id + 1
                    emit(FeedbackGiven(t_ns=t, reward_id=rid, value=-0.5, source="pain", action_id=action_id))
            if t % 1_000_000_000 == 0:
                emit(JointStates(t_ns=t, positions={m: 0.0 for m in MOTORS[:3]}))
        if t >= next_state_t:
            sid, next_id = next_id, next_id + 1
            values = {name: value for name, _, value in recent}
            emit(StateCreated(t_ns=t, state_id=sid, perception_ids=tuple(p for _, p, _ in reversed(recent)),
                              values=values, action_ids=(action_id,)))
            cand = CandidatePath(start_state=sid, node_ids=(sid,), rewards=(1.0,), steps=1, value=1.0,
                                 action_ids=(action_id,))
            emit(DecisionMade(t_ns=t, cycle=cycle, state_id=sid, similar_states=(), candidates=(cand,),
                              chosen=0, best_value=1.0, outcome="decide", reason="synthetic"))
            cycle += 1
            if rng.random() < 0.3:
                rid, next_id = next_id, next_id + 1
                late = disorder > 0 and rng.random() < disorder and last_state_t > 0
                t_r = t - STEP_NS if late else t
                emit(FeedbackGiven(t_ns=t_r, reward_id=rid, value=1.0, source="tutor", note="ok"))
            last_state_t = t
            next_state_t = t + 1_000_000_000
        t += STEP_NS
        for ev in out:
            if budget <= 0:
                break
            budget -= 1
            yield ev
    if ended:
        yield RunEnded(t_ns=t, reason="completed")


def write_log(path: Any, stream: Iterator[Event]) -> Any:
    """Write a stream from :func:`events` to a real MCAP log (closed with its RunEnded if it has one)."""
    from recorders.writer import LogWriter

    items = iter(stream)
    head = next(items)
    last: Event | None = None
    with LogWriter(path, head) as writer:
        for ev in items:
            if isinstance(ev, RunEnded):
                last = ev
                break
            writer.write(ev)
        writer.close(last)
    return path
