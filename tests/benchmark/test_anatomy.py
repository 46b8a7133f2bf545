"""What a run did, counted from its events (pure: synthetic events, no body, no log file)."""

from __future__ import annotations

from mhbp.benchmark.anatomy import anatomy, describe
from recorders.events import (
    DecisionMade,
    FeedbackGiven,
    JointStates,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
    TaskChecked,
)

S = 1_000_000_000


def macro(t: int, action_id: int, engine: str, direction: str) -> MacroActionCreated:
    calls = (MicroCall("function_0005", {"motor": "RArmShx"}),)
    return MacroActionCreated(t_ns=t, action_id=action_id, engine=engine, calls=calls, direction=direction)


def micro(t: int, action_id: int, function: str, joint: str) -> MicroActionExecuted:
    return MicroActionExecuted(t_ns=t, action_id=action_id, index=0, function=function, params={"motor": joint},
                               direction="in" if function == "function_0005" else "out", joint=joint,
                               commanded=None, applied=None, pain=False)


def decision(t: int, outcome: str) -> DecisionMade:
    return DecisionMade(t_ns=t, cycle=1, state_id=1, similar_states=(), candidates=(), chosen=None, best_value=None,
                        outcome=outcome, reason="")


def test_counts_who_moved_what_and_when_the_decisions_started() -> None:
    events = [
        macro(1 * S, 1, "babbling", "out"), micro(1 * S, 1, "function_0002", "RArmElx"),
        decision(2 * S, "perceive"), macro(2 * S, 2, "babbling", "in"), micro(2 * S, 2, "function_0005", "RArmShx"),
        macro(3 * S, 3, "brainstorm", "out"), micro(3 * S, 3, "function_0007", "RArmElx"),
        JointStates(t_ns=3 * S, positions={"RArmShx": 1.0}), JointStates(t_ns=4 * S, positions={"RArmShx": -1.2}),
        TaskChecked(t_ns=4 * S, episode=0, check=1, holds=False, reward=0.0),
        TaskChecked(t_ns=5 * S, episode=0, check=2, holds=True, reward=10.0),
        FeedbackGiven(t_ns=5 * S, reward_id=9, value=10.0, source="task"),
        decision(6 * S, "decide"),
    ]
    a = anatomy(events)
    assert a.macros == {("babbling", "out"): 1, ("babbling", "in"): 1, ("brainstorm", "out"): 1}
    assert a.moves == {"babbling": 1, "brainstorm": 1} and a.reads == {"babbling": 1}
    assert a.joints_moved == {"babbling": {"RArmElx"}, "brainstorm": {"RArmElx"}}
    assert a.outcomes == {"perceive": 1, "decide": 1} and a.first_decide_s == 6.0 and a.first_reward_s == 5.0
    assert a.out_babbles_s == [1.0] and a.time_on_task == 0.5
    assert (a.shoulder_samples, a.shoulder_raised) == (2, 1)
    text = describe("run.mcap", a)
    assert "time on task 0.500" in text and "brainstorm: RArmElx" in text and "perceive 1" in text
    assert a.to_json()["macros"] == {"babbling/in": 1, "babbling/out": 1, "brainstorm/out": 1}
