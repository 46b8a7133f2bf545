"""Realistic example events of every kind, for the log's tests and its benchmark.

:func:`sample_run` builds a plausible run (babbling macro-actions, their micro-actions and
perceptions, rewards, states, decisions, joint states) from a seeded generator, so two
calls with the same seed give equal events and different seeds different ones.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from mhbp.config.model import RunConfig
from recorders.events import (
    ActionChosen,
    CandidatePath,
    DecisionMade,
    EpisodeStarted,
    Event,
    FeedbackGiven,
    InputRejected,
    JointStates,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
    PerceptionRecorded,
    RunEnded,
    RunStarted,
    StateCreated,
    TaskChecked,
)
from recorders.versions import current_versions

MOTORS = ("RArmEly", "RArmShy", "LArmEly", "HeadYaw")
STEP_NS = 250_000_000
"""Simulation time of one micro-action (the baseline's ``micro_action_seconds``)."""


def sample_header(run_id: str = "run-sample", seed: int = 7) -> RunStarted:
    """A run header with the baseline config and this environment's versions."""
    return RunStarted(
        t_ns=0,
        run_id=run_id,
        experiment="baseline",
        seed=seed,
        config=RunConfig().to_dict(),
        body_name="atlas",
        body_sha256="9f2c" * 16,
        versions=current_versions(),
    )


def one_of_each(t_ns: int = 1_000_000_000) -> list[Event]:
    """One realistic instance of every event kind except the header, all at or after ``t_ns``."""
    call = MicroCall("function_0001", {"motor": "RArmEly", "position": {"random": "uniform", "low": -1.0, "high": 1.0}})
    return [
        MacroActionCreated(t_ns, 1, "babbling", (call, MicroCall("function_0005", {"motor": "RArmEly"})), (), 2.0, "mixed"),
        MicroActionExecuted(t_ns, 1, 0, "function_0001", {"motor": "RArmEly", "position": 1.9}, "out",
                            "RArmEly", 1.9, 1.57, True),
        PerceptionRecorded(t_ns + 1, 2, "RArmEly", 1.57, 1, "motor"),
        FeedbackGiven(t_ns + 1, 3, -0.5, "pain", "RArmEly clipped at 1.57", 1),
        StateCreated(t_ns + 2, 4, (2,), {"RArmEly": 1.57}, (1,)),
        DecisionMade(t_ns + 2, 0, 4, (4,), (CandidatePath(4, (4, 3), (-0.5,), 1, -0.6, (1,)),), None, -0.6,
                     "babble", "best path value -0.6 is below the threshold 0.0"),
        JointStates(t_ns + 3, {m: 0.1 * i for i, m in enumerate(MOTORS)}, {m: 0.0 for m in MOTORS}),
        InputRejected(t_ns + 3, "tutor message is not JSON", 17),
        EpisodeStarted(t_ns + 3, 0, "reach", 2, {"RArmShx": 1.0, "RArmElx": -0.3}, (0.17, -0.7, 1.62)),
        TaskChecked(t_ns + 3, 0, 1, True, 10.0),
        ActionChosen(t_ns + 3, "gym", 4, "RArmShx+0.6"),
        RunEnded(t_ns + 4, "completed"),
    ]


def sample_run(seconds: float, rng: np.random.Generator) -> Iterator[Event]:
    """Events of a babbling-like run lasting ``seconds`` of simulation (no header, no end)."""
    next_id = 1
    t = 0
    cycle = 0
    end = int(seconds * 1e9)
    while t < end:
        motor = MOTORS[int(rng.integers(len(MOTORS)))]
        target = float(rng.uniform(-2.0, 2.0))
        action = next_id
        yield MacroActionCreated(t, action, "babbling", (MicroCall("function_0001", {"motor": motor}),
                                                          MicroCall("function_0005", {"motor": motor})), cost=2.0,
                                 direction="mixed")
        applied = max(-1.57, min(1.57, target))
        yield MicroActionExecuted(t, action, 0, "function_0001", {"motor": motor, "position": target}, "out",
                                  motor, target, applied, applied != target)
        t += STEP_NS
        yield PerceptionRecorded(t, action + 1, motor, applied, action, "motor")
        next_id += 2
        if applied != target:
            yield FeedbackGiven(t, next_id, -0.5, "pain", f"{motor} clipped", action)
            next_id += 1
        t += STEP_NS
        yield StateCreated(t, next_id, (action + 1,), {motor: applied}, (action,))
        yield DecisionMade(t, cycle, next_id, (), (), None, None, "babble", "no similar state")
        next_id += 1
        cycle += 1
        if cycle % 2 == 0:
            yield JointStates(t, {m: float(rng.uniform(-1, 1)) for m in MOTORS})
