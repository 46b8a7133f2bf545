"""Loading and discovery: the shipped Atlas body and refusals of bodies that cannot be driven."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from mhbp.body import load_body
from mhbp.errors import BodyError
from mhbp.paths import BODIES_DIR

ATLAS_MOTORS = {
    "BackUbx", "NeckAy",
    *(f"{s}Leg{j}" for s in "LR" for j in ("Uhz", "Mhx", "Lhy", "Kny", "Uay", "Lax")),
    *(f"{s}Arm{j}" for s in "LR" for j in ("Usy", "Shx", "Ely", "Elx", "Uwy", "Mwx")),
}


def test_atlas_has_the_26_webots_motors_with_ranges() -> None:
    body = load_body("atlas")
    assert {j.name for j in body.joints} == ATLAS_MOTORS
    assert len(body.joints) == 26
    for j in body.joints:
        lo, hi = j.range
        assert lo < hi and lo <= j.default <= hi, j
        assert j.drive == "position"
    assert body.other_joints == ["root"]


def test_atlas_mass_sensors_and_sites() -> None:
    body = load_body("atlas")
    assert 85.0 <= float(body.model.body_subtreemass[0]) <= 95.0
    kinds = {name: s.kind for name, s in body.sensors.items()}
    assert kinds == {
        "InnerEarGyro": "gyro", "Accelerometer": "accelerometer", "InertialUnit": "framequat",
        "Gps": "framepos", "DistanceSensor": "rangefinder", "LeftEye": "camera", "RightEye": "camera",
    }
    assert {"right_hand", "left_hand", "head"} <= set(body.sites)


def test_sha256_is_of_the_file_bytes() -> None:
    body = load_body("atlas")
    assert body.sha256 == hashlib.sha256((BODIES_DIR / "atlas.xml").read_bytes()).hexdigest()
    assert body.name == "atlas"


def test_missing_body_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BodyError, match="not found"):
        load_body(str(tmp_path / "nope.xml"))


def test_broken_mjcf_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "broken.xml"
    path.write_text("<mujoco><worldbody><body><geom type='sphere'")
    with pytest.raises(BodyError, match="cannot be loaded"):
        load_body(str(path))


def test_model_without_drivable_motor_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "passive.xml"
    path.write_text(
        "<mujoco><worldbody><body><joint name='j' type='hinge'/><geom type='sphere' size='0.1'/>"
        "</body></worldbody><actuator><velocity joint='j' kv='1'/></actuator></mujoco>"
    )
    with pytest.raises(BodyError, match="nothing the controller can drive"):
        load_body(str(path))


def test_unlimited_torque_joint_gets_pd_drive_and_pi_range(tmp_path: Path) -> None:
    path = tmp_path / "arm.xml"
    path.write_text(
        "<mujoco><worldbody><body><joint name='elbow' type='hinge' limited='false'/>"
        "<geom type='capsule' fromto='0 0 0 0.3 0 0' size='0.03'/></body></worldbody>"
        "<actuator><motor name='m' joint='elbow' gear='10' ctrlrange='-1 1'/></actuator></mujoco>"
    )
    body = load_body(str(path))
    (joint,) = body.joints
    assert joint.name == "elbow" and joint.drive == "pd" and joint.actuator == "m"
    assert joint.range == pytest.approx((-3.141592653589793, 3.141592653589793))
