"""The learners' shared parts: the action set, ε, tie-breaking, and what they perceive of the arm."""

from __future__ import annotations

import numpy as np
import pytest

from mhbp.engines.learners.arm import (
    RIGHT_ARM,
    ArmSenses,
    Move,
    action_set,
    check_arm_config,
    epsilon_at,
    epsilon_greedy,
    normalised,
    pick_best,
)
from mhbp.errors import ConfigError
from recorders.events import PerceptionRecorded
from tests.engines.learners.toy_arm import RANGES, config


def reading(name: str, value: float, action_id: int | None, source: str = "motor") -> PerceptionRecorded:
    return PerceptionRecorded(t_ns=0, perception_id=1, name=name, value=value, action_id=action_id, source=source)


def test_action_set_is_stay_then_minus_and_plus_per_joint_in_order() -> None:
    moves = action_set(("RArmShx", "RArmEly"), 0.3)
    assert moves == (Move(None), Move("RArmShx", -0.3), Move("RArmShx", 0.3), Move("RArmEly", -0.3), Move("RArmEly", 0.3))
    assert [m.label for m in moves] == ["stay", "RArmShx-0.3", "RArmShx+0.3", "RArmEly-0.3", "RArmEly+0.3"]


def test_epsilon_decays_from_start_to_end_by_half_lives() -> None:
    assert epsilon_at(0, 0.5, 0.1, 60.0) == pytest.approx(0.5)
    assert epsilon_at(60_000_000_000, 0.5, 0.1, 60.0) == pytest.approx(0.3)
    assert epsilon_at(120_000_000_000, 0.5, 0.1, 60.0) == pytest.approx(0.2)
    assert epsilon_at(10**15, 0.5, 0.1, 60.0) == pytest.approx(0.1)
    assert epsilon_at(0, 0.5, 0.1, 0.0) == 0.1


def test_ties_are_broken_by_the_stream_and_only_among_the_best() -> None:
    values = np.array([1.0, 3.0, 0.0, 3.0, 3.0])
    picks = [pick_best(values, np.random.default_rng(seed)) for seed in range(40)]
    assert set(picks) == {1, 3, 4}
    assert picks == [pick_best(values, np.random.default_rng(seed)) for seed in range(40)]
    assert pick_best(np.array([0.0, 2.0, 1.0]), np.random.default_rng(0)) == 1


def test_epsilon_greedy_explores_at_about_epsilon() -> None:
    rng = np.random.default_rng(7)
    values = np.array([0.0, 0.0, 5.0, 0.0])
    picks = np.array([epsilon_greedy(values, 0.4, rng) for _ in range(4000)])
    assert abs(float((picks != 2).mean()) - 0.4 * 3 / 4) < 0.03
    assert all(epsilon_greedy(values, 0.0, rng) == 2 for _ in range(50))


def test_normalised_maps_ranges_to_unit_interval() -> None:
    low, high = np.array([-1.0, 0.0]), np.array([1.0, 4.0])
    assert normalised(np.array([-1.0, 4.0]), low, high).tolist() == [0.0, 1.0]
    assert normalised(np.array([0.0, 1.0]), low, high).tolist() == [0.5, 0.25]


def test_senses_need_every_joint_first_then_track_readings() -> None:
    senses = ArmSenses(RIGHT_ARM, RANGES)
    assert senses.needs() == RIGHT_ARM and senses.state() is None
    senses.expect(5, Move("RArmUsy", 0.0), readings=6)
    for i, joint in enumerate(RIGHT_ARM):
        assert senses.pending == 6 - i
        senses.observe(reading(joint, 0.1 * i, 5))
    assert senses.pending == 0 and senses.needs() == ()
    assert senses.state().tolist() == pytest.approx([0.1 * i for i in range(6)])
    assert not senses.take_surprise()


def test_a_reading_unlike_the_prediction_makes_every_other_joint_stale() -> None:
    senses = ArmSenses(RIGHT_ARM, RANGES)
    senses.expect(1, Move("RArmUsy", 0.0), readings=6)
    for joint in RIGHT_ARM:
        senses.observe(reading(joint, 0.0, 1))
    senses.expect(2, Move("RArmShx", -0.4), readings=1)
    senses.observe(reading("RArmShx", -0.4, 2))  # as predicted
    assert not senses.take_surprise() and senses.state() is not None
    senses.expect(3, Move("RArmShx", -0.4), readings=1)
    senses.observe(reading("RArmShx", 0.2, 3))  # the body was moved from outside
    assert senses.take_surprise() and not senses.take_surprise()
    assert senses.state() is None
    assert senses.needs() == tuple(j for j in RIGHT_ARM if j != "RArmShx")


def test_a_move_past_the_range_is_predicted_clipped() -> None:
    senses = ArmSenses(("RArmEly",), RANGES)
    senses.expect(1, Move("RArmEly", 0.0), readings=1)
    senses.observe(reading("RArmEly", 3.0, 1))
    senses.expect(2, Move("RArmEly", 0.4), readings=1)
    senses.observe(reading("RArmEly", 3.14, 2))
    assert not senses.take_surprise() and senses.state().tolist() == [3.14]


def test_other_engines_readings_are_kept_but_never_surprise_and_sensors_are_ignored() -> None:
    senses = ArmSenses(("RArmShx",), RANGES)
    senses.expect(1, Move("RArmShx", 0.0), readings=1)
    senses.observe(reading("RArmShx", 0.5, 99))  # someone else's perception: a reading, not mine
    assert senses.pending == 1 and senses.state().tolist() == [0.5]
    senses.observe(reading("RArmShx", 9.0, 1, source="sensor"))
    senses.observe(reading("Target.x", 1.0, 1))
    assert senses.pending == 1 and senses.state().tolist() == [0.5]


@pytest.mark.parametrize(("change", "words"), [
    ({"joints": ()}, "joints is empty"),
    ({"joints": ("RArmShx", "RArmShx")}, "names a joint twice"),
    ({"joints": ("RArmShy",)}, "the body has no motor 'RArmShy'"),
    ({"enabled": ("function_0005",)}, "needs function_0007"),
    ({"out_motors": ("RArmShx",)}, "micro_actions.out_motors leaves out"),
    ({"keeps": False}, "f0007_keeps_position = true"),
])
def test_a_run_the_learner_cannot_act_in_is_refused_in_one_line(change, words) -> None:
    import dataclasses

    base = config()
    ma = base.micro_actions
    if "enabled" in change:
        ma = dataclasses.replace(ma, enabled=change["enabled"])
    if "out_motors" in change:
        ma = dataclasses.replace(ma, out_motors=change["out_motors"])
    if "keeps" in change:
        ma = dataclasses.replace(ma, f0007_keeps_position=False)
    joints = change.get("joints", RIGHT_ARM)
    with pytest.raises(ConfigError) as err:
        check_arm_config(dataclasses.replace(base, micro_actions=ma), joints, RANGES, "qtable")
    assert words in str(err.value) and "\n" not in str(err.value)


def test_a_task_perception_is_the_context_and_a_reset() -> None:
    """What the task perceives (source ``task``) names the context; a fresh one makes every joint
    stale (the world reset the arm), whether or not its values changed."""
    senses = ArmSenses(RIGHT_ARM, RANGES)
    for joint in RIGHT_ARM:
        senses.observe(reading(joint, 0.1, None))
    assert senses.state() is not None and senses.context == 0
    for name, value in (("Target.x", 0.17), ("Target.y", -0.7), ("Target.z", 1.62)):
        senses.observe(reading(name, value, None, source="task"))
    first = senses.context
    assert first != 0 and senses.state() is None and senses.take_surprise()
    for joint in RIGHT_ARM:
        senses.observe(reading(joint, 0.2, None))
    for name, value in (("Target.x", -0.18), ("Target.y", -0.74), ("Target.z", 1.68)):
        senses.observe(reading(name, value, None, source="task"))
    second = senses.context
    assert second not in (0, first) and senses.state() is None
    for name, value in (("Target.x", 0.17), ("Target.y", -0.7), ("Target.z", 1.62)):
        senses.observe(reading(name, value, None, source="task"))
    assert senses.context == first, "the same readings are the same context"
    assert senses.take_surprise() and senses.needs() == RIGHT_ARM
