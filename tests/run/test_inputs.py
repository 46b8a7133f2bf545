"""The one rule for taking a run's external input back from its log (pure logic, no MuJoCo, no Neo4j)."""

from __future__ import annotations

from mhbp.run.inputs import LogInputSource, inputs_from_log
from mhbp.run.tutor_protocol import TutorRejected, TutorReward
from recorders.events import FeedbackGiven, InputRejected, RunStarted


def _header(kind: str) -> RunStarted:
    return RunStarted(t_ns=0, run_id="r", experiment="baseline", seed=0, config={"tutor": {"kind": kind}},
                      body_name="atlas", body_sha256="0" * 64, versions={})


def _events(kind: str) -> list:
    return [
        _header(kind),
        FeedbackGiven(t_ns=5, reward_id=1, value=2.0, source="tutor", note="well done"),
        FeedbackGiven(t_ns=6, reward_id=2, value=0.1, source="intrinsic", note="curiosity"),
        FeedbackGiven(t_ns=7, reward_id=3, value=-0.5, source="pain", note=""),
        InputRejected(t_ns=8, reason="malformed message: not JSON", size=12),
        FeedbackGiven(t_ns=9, reward_id=4, value=-1.0, source="tutor", note=""),
    ]


def test_a_human_tutors_rewards_and_every_refusal_are_external_input() -> None:
    assert inputs_from_log(_events("human")) == [
        (5, TutorReward(2.0, "well done")),
        (8, TutorRejected("malformed message: not JSON", 12)),
        (9, TutorReward(-1.0, "")),
    ]


def test_a_scripted_tutors_rewards_are_computed_again_not_fed_back() -> None:
    # the scripted tutor's FeedbackGiven(source="tutor") come from the seeded script; a refusal can
    # only come from outside, so it is external input whatever the tutor kind
    expected = [(8, TutorRejected("malformed message: not JSON", 12))]
    assert inputs_from_log(_events("scripted")) == expected
    assert inputs_from_log(_events("none")) == expected


def test_the_log_source_hands_out_each_item_once_its_time_is_reached() -> None:
    source = LogInputSource.from_log(_events("human"))
    assert source.poll(4) == []
    assert source.poll(8) == [TutorReward(2.0, "well done"), TutorRejected("malformed message: not JSON", 12)]
    assert source.poll(8) == []
    assert source.poll(100) == [TutorReward(-1.0, "")]
