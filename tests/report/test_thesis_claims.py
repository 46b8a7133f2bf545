"""The thesis claims as checks (mhbp/report/thesis_claims.py) on hand-made runs: each predicate
holds on a run that shows the thesis's result and fails on one that does not."""

from __future__ import annotations

from mhbp.config.experiments import load_config
from mhbp.report.thesis_claims import CLAIMS, RunEvents, verdict
from recorders.events import (
    CandidatePath,
    DecisionMade,
    FeedbackGiven,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
    PerceptionRecorded,
    RunEnded,
    RunStarted,
    StateCreated,
)

S = 1_000_000_000


def header(experiment: str) -> RunStarted:
    return RunStarted(t_ns=0, run_id=f"{experiment}-test", experiment=experiment, seed=1,
                      config=load_config(experiment).to_dict(), body_name="atlas", body_sha256="0" * 64,
                      versions={"mhbp": "test"})


def path(value: float) -> CandidatePath:
    return CandidatePath(start_state=1, node_ids=(1, 2), rewards=(value,), steps=1, value=value, action_ids=(5,))


def cycle(t: int, similar=(), candidates=(), outcome="nothing") -> DecisionMade:
    chosen = 0 if outcome == "decide" else None
    best = max((c.value for c in candidates), default=None)
    return DecisionMade(t_ns=t * S, cycle=t, state_id=100 + t, similar_states=tuple(similar),
                        candidates=tuple(candidates), chosen=chosen, best_value=best, outcome=outcome, reason="test")


def move(t: int, function="function_0002", joint="RArmShx", pain=False) -> MicroActionExecuted:
    return MicroActionExecuted(t_ns=t * S, action_id=5, index=0, function=function, params={}, direction="out",
                               joint=joint, commanded=1.0, applied=1.0, pain=pain)


def macro(t: int, engine="babbling", n=2) -> MacroActionCreated:
    calls = tuple(MicroCall("function_0002", {"name": "RArmShx", "position": 1.0}) for _ in range(n))
    return MacroActionCreated(t_ns=t * S, action_id=200 + t, engine=engine, calls=calls)


def judge(experiment: str, *events) -> tuple[bool, str]:
    run = RunEvents.of([header(experiment), *events, RunEnded(t_ns=20 * S, reason="completed")])
    v = verdict(run)
    assert v is not None
    return v.holds, v.evidence


def test_every_experiment_has_a_claim_quoting_the_thesis() -> None:
    names = ["baseline"] + [f"experiment-{i:02d}" for i in range(1, 12)]
    assert list(CLAIMS) == names
    assert all(c.thesis and c.check for c in CLAIMS.values())


def test_01_function_0006_never_runs() -> None:
    assert judge("experiment-01", macro(1), move(1))[0]
    holds, evidence = judge("experiment-01", macro(1), move(1), move(2, function="function_0006", joint=None))
    assert not holds and "function_0006 ran 1 times" in evidence


def test_02_undecided_cycles_explore() -> None:
    assert judge("experiment-02", cycle(1, outcome="babble"), cycle(2, outcome="brainstorm"))[0]
    assert not judge("experiment-02", cycle(1, outcome="babble"), cycle(2, outcome="nothing"))[0]


def test_04_no_similar_state_in_most_cycles() -> None:
    assert judge("experiment-04", cycle(1), cycle(2), cycle(3, similar=(7,)))[0]
    assert not judge("experiment-04", cycle(1), cycle(2, similar=(7,)), cycle(3, similar=(7,)))[0]


def test_05_similar_states_but_no_path() -> None:
    assert judge("experiment-05", cycle(1, similar=(7,)), cycle(2))[0]
    assert not judge("experiment-05", cycle(1, similar=(7,), candidates=(path(-0.6),)))[0]
    assert not judge("experiment-05", cycle(1), cycle(2))[0]  # no similar state at all


def test_06_relationships_from_the_event_stream() -> None:
    state = StateCreated(t_ns=S, state_id=3, perception_ids=(4,), values={"RArmShx": 0.1})
    seen = PerceptionRecorded(t_ns=S, perception_id=4, name="RArmShx", value=0.1, action_id=200 + 1)
    assert judge("experiment-06", macro(1), seen, state, StateCreated(t_ns=2 * S, state_id=6, perception_ids=(), values={}))[0]
    assert not judge("experiment-05", macro(1), seen, state)[0]  # SEQUENCE and no similar states


def test_07_pain_reward_nodes() -> None:
    pain = FeedbackGiven(t_ns=S, reward_id=9, value=-0.5, source="pain", action_id=5)
    assert judge("experiment-07", move(1, pain=True), pain)[0]
    assert not judge("experiment-07", move(1, pain=True))[0]


def test_08_paths_below_the_threshold_and_no_decision() -> None:
    assert judge("experiment-08", cycle(1, similar=(7,), candidates=(path(-0.6), path(-5.6))))[0]
    holds, evidence = judge("experiment-08", cycle(1, similar=(7,), candidates=(path(1.2),), outcome="decide"))
    assert not holds and "pathsMaxValue +1" in evidence
    assert not judge("experiment-08", cycle(1, similar=(7,)))[0]  # no path at all


def test_09_decisions_on_positive_paths() -> None:
    assert judge("experiment-09", cycle(1, similar=(7,), candidates=(path(1.2),), outcome="decide"))[0]
    assert not judge("experiment-09", cycle(1, similar=(7,), candidates=(path(-0.6),)))[0]


def test_10_only_the_right_arm_moves() -> None:
    assert judge("experiment-10", move(1), move(2, joint="RArmElx"))[0]
    holds, evidence = judge("experiment-10", move(1), move(2, joint="LLegKny"))
    assert not holds and "LLegKny" in evidence


def test_11_tutor_rewards_sometimes_and_decisions() -> None:
    reward = FeedbackGiven(t_ns=3 * S, reward_id=9, value=10.0, source="tutor")
    decided = cycle(4, similar=(7,), candidates=(path(9.9),), outcome="decide")
    assert judge("experiment-11", reward, decided)[0]
    assert not judge("experiment-11", decided)[0]  # the tutor never rewarded
    assert not judge("experiment-11", reward, cycle(4))[0]  # no decision
    every = [FeedbackGiven(t_ns=t * S, reward_id=10 + t, value=10.0, source="tutor") for t in range(20)]
    assert not judge("experiment-11", *every, decided)[0]  # rewarded at every look: not "sometimes"
