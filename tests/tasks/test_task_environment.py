"""The task environment on the real body (MuJoCo): resets to the configured poses, the seeded
order, the check schedule, the rewards, and a simulation that stays stable under resets."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.body.controller import Controller
from mhbp.body.model import load_body
from mhbp.config.model import RunConfig, TaskSection
from mhbp.errors import BodyError
from mhbp.ids import IdCounter
from mhbp.tasks.environment import TARGET_NAMES, TaskEnvironment
from mhbp.tasks.poses import LOW_POSES, REACH_TARGETS, RIGHT_ARM, pose_positions
from recorders.events import EpisodeStarted, FeedbackGiven, MicroCall, PerceptionRecorded, TaskChecked

NS = 1_000_000_000


def _config(**task: object) -> RunConfig:
    return dataclasses.replace(RunConfig(), task=TaskSection(**{"kind": "arm-over-head", **task}))


def _reward(t_ns: int, value: float, note: str) -> FeedbackGiven:
    return FeedbackGiven(t_ns=t_ns, reward_id=0, value=value, source="task", note=note)


def _env(config: RunConfig, seed: int = 1) -> tuple[Controller, TaskEnvironment]:
    controller = Controller(load_body("atlas"), config)
    return controller, TaskEnvironment(config, seed, controller, IdCounter(), _reward)


def _run_until(controller: Controller, env: TaskEnvironment, end_ns: int, between=None) -> list:
    """Fire the environment whenever due (as the agent loop does) up to and including ``end_ns``,
    advancing the body in between."""
    events: list = []
    while True:
        events.extend(env.fire(controller.time_ns))
        if controller.time_ns >= end_ns:
            return events
        if between is not None:
            between(controller)
        due = env.next_due()
        controller.advance((min(due, end_ns) - controller.time_ns) / NS)


def test_every_low_pose_is_set_exactly_and_leaves_the_hand_clearly_below_the_head() -> None:
    controller = Controller(load_body("atlas"), RunConfig())
    data = controller.body.data
    for index in range(len(LOW_POSES)):
        pose = pose_positions(index)
        controller.set_pose(pose)
        for motor, value in pose.items():
            joint = controller.body.joints[[j.name for j in controller.body.joints].index(motor)]
            assert controller.measured(motor) == value, f"pose {index}: {motor} measured right after the reset"
            assert data.qvel[joint.dofadr] == 0.0 and controller.remembered(motor) == value
            assert data.ctrl[joint.actuator_id] == value, "the motor's target is the pose"
        controller.advance(2.0)
        margin = controller.site_position("head")[2] - controller.site_position("right_hand")[2]
        assert margin > 0.3, f"pose {index}: the right hand is only {margin:.3f} m below the head"
        assert max(abs(controller.measured(m) - v) for m, v in pose.items()) < 0.05, "the motors hold the pose"


def test_a_pose_outside_a_range_is_refused() -> None:
    controller = Controller(load_body("atlas"), RunConfig())
    with pytest.raises(BodyError, match="RArmElx = 0.5 is outside"):
        controller.set_pose({"RArmShx": 0.1, "RArmElx": 0.5})
    assert controller.measured("RArmShx") == 0.0, "nothing is set when one value is refused"


def test_episodes_use_each_pose_once_per_block_of_eight_in_a_seeded_order() -> None:
    config = _config(episode_seconds=1.0, check_seconds=1.0)
    orders = {}
    for seed in (4, 4, 5):
        controller, env = _env(config, seed)
        events = _run_until(controller, env, 24 * NS)
        starts = [e for e in events if isinstance(e, EpisodeStarted)]
        assert [e.episode for e in starts] == list(range(25)) and [e.t_ns for e in starts] == [k * NS for k in range(25)]
        poses = [e.pose for e in starts]
        for block in range(3):
            assert sorted(poses[8 * block: 8 * block + 8]) == list(range(8)), "each block uses every pose once"
        assert all(e.positions == pose_positions(e.pose) for e in starts)
        orders.setdefault(seed, []).append(poses)
    assert orders[4][0] == orders[4][1], "the same seed gives the same order"
    assert orders[4][0] != orders[5][0], "another seed another order"


def test_twenty_checks_per_episode_and_a_check_comes_before_the_next_episode() -> None:
    controller, env = _env(_config())
    events = _run_until(controller, env, 40 * NS)
    checks = [e for e in events if isinstance(e, TaskChecked)]
    assert [(c.episode, c.check) for c in checks] == [(k, j) for k in range(2) for j in range(1, 21)]
    assert [c.t_ns for c in checks] == [(20 * k + j) * NS for k in range(2) for j in range(1, 21)]
    at_20 = [type(e).__name__ for e in events if e.t_ns == 20 * NS]
    assert at_20 == ["TaskChecked", "EpisodeStarted"], "at a shared instant the check comes first"
    assert not any(c.holds for c in checks) and not any(isinstance(e, FeedbackGiven) for e in events), \
        "a low pose held still never meets the task"


def test_a_raised_arm_holds_and_is_rewarded_after_its_check() -> None:
    controller, env = _env(_config(reward=7.0))

    def raise_arm(c: Controller) -> None:  # what a perfect agent would do right after each reset
        if c.time_ns % (20 * NS) == 0:
            c.execute(1, 0, MicroCall("function_0002", {"motor": "RArmShx", "position": -1.5, "multiplier": 1.0}),
                      np.random.default_rng(0), IdCounter())

    events = _run_until(controller, env, 20 * NS, between=raise_arm)
    checks = [e for e in events if isinstance(e, TaskChecked)]
    assert sum(c.holds for c in checks) >= 19, "the raised arm holds from the first or second check on"
    rewards = [e for e in events if isinstance(e, FeedbackGiven)]
    assert len(rewards) == sum(c.holds for c in checks) and all(r.value == 7.0 and r.source == "task" for r in rewards)
    for reward in rewards:
        before = events[events.index(reward) - 1]
        assert isinstance(before, TaskChecked) and before.holds and before.reward == 7.0 and before.t_ns == reward.t_ns


def test_probability_and_shuffled_rewards_draw_one_number_per_check() -> None:
    controller, env = _env(_config(rewards="shuffled", shuffled_rate=0.5))
    events = _run_until(controller, env, 200 * NS)
    checks = [e for e in events if isinstance(e, TaskChecked)]
    given = [c for c in checks if c.reward > 0]
    assert len(checks) == 200 and not any(c.holds for c in checks)
    assert 70 <= len(given) <= 130, f"shuffled rewards at rate 0.5 whether the task holds or not ({len(given)}/200)"
    controller, env = _env(_config(probability=0.0))
    controller.set_pose({"RArmShx": -1.5})
    assert not any(isinstance(e, FeedbackGiven) for e in _run_until(controller, env, 3 * NS))


def test_reach_gives_its_target_as_perceptions_and_holds_at_the_target() -> None:
    config = _config(kind="reach")
    controller = Controller(load_body("atlas"), config)
    ids = IdCounter()
    env = TaskEnvironment(config, 2, controller, ids, _reward)
    events = env.fire(0)
    start = events[0]
    assert isinstance(start, EpisodeStarted) and start.target in REACH_TARGETS
    perceived = [e for e in events[1:] if isinstance(e, PerceptionRecorded)]
    assert [(p.name, p.value, p.source, p.action_id) for p in perceived] == \
        [(n, v, "task", None) for n, v in zip(TARGET_NAMES, start.target)]
    assert not env.holds()
    arm = {(0.17, -0.70, 1.62): (0.5, 0.3, 0, -1.2, 0, 0), (-0.18, -0.74, 1.68): (-0.5, 0.0, 0, -0.8, 0, 0),
           (0.29, -0.64, 1.80): (0.8, -0.3, 0.5, -0.5, 0, 0), (0.33, -0.56, 1.33): (0.0, 0.6, 1.2, -1.5, 0, 0)}
    controller.set_pose(dict(zip(RIGHT_ARM, arm[start.target])))
    controller.advance(1.0)
    assert env.holds(), "the hand at the pose the target was measured from is within reach_radius"


def test_resets_keep_the_simulation_stable() -> None:
    """Thirty resets in a row, each into an arm swinging to random targets: the body keeps standing."""
    controller, env = _env(_config(episode_seconds=2.0, check_seconds=1.0))
    rng = np.random.default_rng(3)

    def swing(c: Controller) -> None:
        motor = RIGHT_ARM[int(rng.integers(6))]
        lo, hi = c.ranges[motor]
        c.execute(1, 0, MicroCall("function_0002", {"motor": motor, "position": float(rng.uniform(lo, hi)),
                                                      "multiplier": 1.0}), rng, IdCounter())

    _run_until(controller, env, 60 * NS, between=swing)
    data = controller.body.data
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert abs(controller.site_position("pelvis")[2] - 0.95) < 0.03, "the pelvis stays at its height"
    assert abs(controller.site_position("head")[2] - 1.66) < 0.03, "the head stays where it was"
    assert float(np.max(np.abs(data.qvel))) < 50.0
