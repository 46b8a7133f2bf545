"""Driving MJCF models that are not ours through the same controller."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mhbp.body import Controller, load_body
from mhbp.config.model import RunConfig
from mhbp.ids import IdCounter
from recorders.events import MicroCall

gymnasium = pytest.importorskip("gymnasium")
HUMANOID = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets" / "humanoid.xml"


def test_gymnasium_humanoid_is_discovered_as_torque_motors() -> None:
    body = load_body(str(HUMANOID))
    assert body.name == "humanoid"
    assert len(body.joints) == 17
    assert {j.drive for j in body.joints} == {"pd"}
    assert "right_elbow" in {j.name for j in body.joints}
    knee = body.joint("right_knee")
    assert knee.range == pytest.approx((np.deg2rad(-160), np.deg2rad(-2)))
    assert knee.default == pytest.approx(np.deg2rad(-2))  # qpos0 = 0 clipped into the range


@pytest.mark.parametrize(("motor", "target"), [("right_elbow", -1.2), ("left_shoulder1", 1.0),
                                              ("right_hip_y", -1.0), ("abdomen_z", 0.5), ("left_knee", -1.0)])
def test_gymnasium_humanoid_joint_moves_toward_its_target(motor: str, target: float) -> None:
    controller = Controller(load_body(str(HUMANOID)), RunConfig())
    assert controller.body.model.opt.timestep == RunConfig().run.timestep
    start = controller.measured(motor)
    (event,) = controller.execute(1, 0, MicroCall("function_0002", {"motor": motor, "position": target}),
                                  np.random.default_rng(0), IdCounter())
    assert event.pain is False
    controller.advance(0.25)  # 0.5 s after the command, while the (unbalanced) humanoid falls
    assert abs(controller.measured(motor) - target) < 0.25 * abs(start - target)


def test_gymnasium_humanoid_pain_and_perception() -> None:
    controller = Controller(load_body(str(HUMANOID)), RunConfig())
    rng, ids = np.random.default_rng(0), IdCounter()
    (event,) = controller.execute(1, 0, MicroCall("function_0002", {"motor": "right_knee", "position": 0.5}), rng, ids)
    assert event.pain is True and event.applied == pytest.approx(np.deg2rad(-2))
    _, perception = controller.execute(1, 1, MicroCall("function_0005", {"motor": "right_knee"}), rng, ids)
    assert perception.value == pytest.approx(np.deg2rad(-2))


def test_position_actuated_arm_written_in_a_test(tmp_path: Path) -> None:
    path = tmp_path / "arm.xml"
    path.write_text(
        "<mujoco><compiler angle='radian'/><option gravity='0 0 0'/><worldbody><body name='upper'>"
        "<joint name='shoulder' type='hinge' axis='0 0 1' range='-1 1'/>"
        "<geom type='capsule' fromto='0 0 0 0.3 0 0' size='0.03'/></body></worldbody>"
        "<actuator><position joint='shoulder' kp='20' kv='1'/></actuator></mujoco>"
    )
    controller = Controller(load_body(str(path)), RunConfig())
    controller.execute(1, 0, MicroCall("function_0002", {"motor": "shoulder", "position": 0.8}),
                       np.random.default_rng(0), IdCounter())
    controller.advance(2.0)
    assert controller.measured("shoulder") == pytest.approx(0.8, abs=0.02)


def test_pd_loop_applies_the_documented_law(tmp_path: Path) -> None:
    import math

    import mujoco

    from mhbp.body.controller import PD_HZ

    path = tmp_path / "torque_arm.xml"
    path.write_text(
        "<mujoco><compiler angle='radian'/><option gravity='0 0 0'/><worldbody><body name='upper'>"
        "<joint name='shoulder' type='hinge' axis='0 0 1' range='-1 1' armature='0.01'/>"
        "<geom type='capsule' fromto='0 0 0 0.3 0 0' size='0.03' mass='1'/></body></worldbody>"
        "<actuator><motor joint='shoulder' gear='7' ctrlrange='-2 2'/></actuator></mujoco>"
    )
    controller = Controller(load_body(str(path)), RunConfig())
    model, data = controller.body.model, controller.body.data
    kp, kd = controller.pd_gains["shoulder"]
    w = 2 * math.pi * PD_HZ
    assert kp == pytest.approx(model.dof_M0[0] * w * w) and kd == pytest.approx(2 * model.dof_M0[0] * w)
    controller.execute(1, 0, MicroCall("function_0002", {"motor": "shoulder", "position": 0.05}),
                       np.random.default_rng(0), IdCounter())
    mujoco.mj_forward(model, data)
    q, qd = float(data.qpos[0]), float(data.qvel[0])
    expected = float(np.clip(kp * (0.05 - q) - kd * qd, -14.0, 14.0))  # ±gear * max|ctrl|
    assert float(data.qfrc_actuator[0]) == pytest.approx(expected, rel=1e-9, abs=1e-9)
    controller.execute(1, 1, MicroCall("function_0002", {"motor": "shoulder", "position": 0.9}),
                       np.random.default_rng(0), IdCounter())
    mujoco.mj_forward(model, data)
    assert abs(float(data.qfrc_actuator[0])) <= 14.0 + 1e-9  # saturated at the motor's strength
    controller.advance(2.0)
    assert controller.measured("shoulder") == pytest.approx(0.9, abs=0.02)
