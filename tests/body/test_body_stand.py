"""The default body stands with all motors at default; same calls + same seed = same bytes."""

from __future__ import annotations

import numpy as np

from mhbp.body import Controller, load_body
from mhbp.config.model import RunConfig
from mhbp.ids import IdCounter
from recorders.events import MicroCall


def test_atlas_holds_a_standing_pose_for_10_seconds() -> None:
    controller = Controller(load_body("atlas"), RunConfig())
    start = controller.site_position("head")
    lowest = start[2]
    for _ in range(20):
        controller.advance(0.5)
        lowest = min(lowest, controller.site_position("head")[2])
    end = controller.site_position("head")
    assert controller.time_ns == 10_000_000_000
    assert start[2] > 1.5
    assert start[2] - lowest < 0.03
    assert np.linalg.norm(end[:2] - start[:2]) < 0.03


def test_moving_the_arm_moves_the_hand_above_the_head() -> None:
    controller = Controller(load_body("atlas"), RunConfig())
    assert controller.site_position("right_hand")[2] < controller.site_position("head")[2]
    controller.execute(1, 0, MicroCall("function_0002", {"motor": "RArmShx", "position": -1.5}),
                       np.random.default_rng(0), IdCounter())
    controller.advance(1.0)
    assert controller.site_position("right_hand")[2] > controller.site_position("head")[2] + 0.2


def test_lifting_a_leg_makes_the_body_fall() -> None:
    controller = Controller(load_body("atlas"), RunConfig())
    rng, ids = np.random.default_rng(0), IdCounter()
    controller.execute(1, 0, MicroCall("function_0002", {"motor": "RLegLhy", "position": -1.5}), rng, ids)
    controller.execute(1, 1, MicroCall("function_0002", {"motor": "LArmUsy", "position": 1.9}), rng, ids)
    controller.advance(4.0)
    assert controller.site_position("head")[2] < 1.0


def _random_session(seed: int) -> tuple[bytes, list]:
    controller = Controller(load_body("atlas"), RunConfig())
    rng, ids = np.random.default_rng(seed), IdCounter()
    motors = controller.motors
    events = []
    for k in range(30):
        motor = motors[int(rng.integers(len(motors)))]
        call = MicroCall("function_0002" if k % 2 else "function_0007",
                         {"motor": motor, "position": {"random": "uniform", "low": -2.0, "high": 2.0}} if k % 2
                         else {"motor": motor, "delta": {"random": "uniform", "low": -0.5, "high": 0.5}})
        events += controller.execute(k, 0, call, rng, ids)
        events += controller.execute(k, 1, MicroCall("function_0003", {"sensor": "InertialUnit"}), rng, ids)
    data = controller.body.data
    return data.qpos.tobytes() + data.qvel.tobytes(), events


def test_same_calls_same_seed_give_bit_identical_joint_states() -> None:
    state_a, events_a = _random_session(42)
    state_b, events_b = _random_session(42)
    state_c, _ = _random_session(43)
    assert state_a == state_b
    assert events_a == events_b
    assert state_a != state_c


def test_reading_sensors_does_not_disturb_the_simulation() -> None:
    def run(read: bool) -> bytes:
        controller = Controller(load_body("atlas"), RunConfig())
        rng, ids = np.random.default_rng(0), IdCounter()
        controller.execute(1, 0, MicroCall("function_0002", {"motor": "RArmShx", "position": -1.0}), rng, ids)
        for i in range(4):
            if read:
                controller.execute(2, i, MicroCall("function_0003", {"sensor": "Accelerometer"}), rng, ids)
            else:
                controller.execute(2, i, MicroCall("function_0004", {"seconds": 0.0}), rng, ids)
        d = controller.body.data
        return d.qpos.tobytes() + d.qvel.tobytes()

    assert run(True) == run(False)


def test_leaning_the_torso_with_the_arms_out_rolls_the_body_over() -> None:
    import mujoco

    controller = Controller(load_body("atlas"), RunConfig())
    rng, ids = np.random.default_rng(0), IdCounter()
    for motor, position in (("BackUbx", 0.52), ("LArmShx", -1.5), ("RArmShx", 1.5)):
        controller.execute(1, 0, MicroCall("function_0002", {"motor": motor, "position": position}), rng, ids)
    controller.advance(3.0)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, controller.body.data.qpos[3:7])
    tilt = np.degrees(np.arccos(rot[8]))  # angle between the pelvis's up axis and the world's
    assert tilt > 45.0
    assert controller.site_position("head")[2] < 1.0


def test_camera_readings_are_reproducible() -> None:
    def read() -> list[float]:
        controller = Controller(load_body("atlas"), RunConfig())
        controller.advance(0.5)
        events = controller.execute(1, 0, MicroCall("function_0003", {"sensor": "RightEye"}),
                                    np.random.default_rng(0), IdCounter())
        controller.close()
        return [e.value for e in events[1:]]

    first, second = read(), read()
    assert len(first) == 9 and first == second
