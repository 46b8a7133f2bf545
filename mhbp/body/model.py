"""Loading an MJCF body and discovering what the controller can drive and read.

Discovery rules (any MJCF model, not only ours):

* A **motor** is a hinge or slide joint with an actuator on it (joint transmission). Its name is
  the joint's name. A ``position``-type actuator (gain ``kp``, bias ``-kp·q``) is driven directly;
  a ``motor``-type actuator (fixed gain, no bias: a torque motor) is driven through the
  controller's PD loop. Other actuator kinds (velocity, muscles, tendons, sites) are listed but
  not driven. A model with no motor at all is refused (:class:`BodyError`).
* A motor's **range** is its joint range when the joint is limited, else the position actuator's
  ``ctrlrange``, else ±π for a hinge (±1 m for a slide). Commands outside the range are pain.
* A motor's **default** is the joint's value in the keyframe named ``default`` if the model has
  one, else the model's reference pose (``qpos0``), clipped to the range.
* **Sensors** are the model's named sensors plus its cameras (read as a small intensity grid).
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mhbp.errors import BodyError, did_you_mean
from mhbp.paths import BODIES_DIR, file_kind

DEFAULT_KEYFRAME = "default"
CAMERA_GRID = (3, 3)
"""Rows, columns of the intensity grid a camera reading gives (``perception`` reads it; a camera
sensor's dimension is its cell count)."""
_JOINT_TRN = (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT))
_MOVING_JOINTS = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


@dataclass(frozen=True)
class JointInfo:
    """One drivable joint (a motor)."""

    name: str
    kind: str
    """``hinge`` or ``slide``."""
    range: tuple[float, float]
    default: float
    qposadr: int
    dofadr: int
    actuator: str
    """Name of the actuator that drives it."""
    drive: str
    """``position`` (actuator holds the target itself) or ``pd`` (torque motor, controller's PD loop)."""
    actuator_id: int


@dataclass(frozen=True)
class ActuatorInfo:
    name: str
    target: str
    """The joint (or other object) it acts on."""
    kind: str
    """``position``, ``motor`` (torque) or ``other``."""
    ctrlrange: tuple[float, float] | None


@dataclass(frozen=True)
class SensorInfo:
    name: str
    kind: str
    """MuJoCo sensor type in lower case (``gyro``, ``framequat`` …) or ``camera``."""
    dim: int
    """Number of values one reading gives (for a camera: the grid cells)."""
    adr: int = -1
    """Offset in ``data.sensordata``; -1 for a camera."""


@dataclass
class Body:
    """A loaded MJCF model with what discovery found in it."""

    name: str
    path: Path
    sha256: str
    model: mujoco.MjModel
    data: mujoco.MjData
    joints: list[JointInfo]
    actuators: list[ActuatorInfo]
    sensors: dict[str, SensorInfo]
    sites: list[str]
    cameras: list[str]
    other_joints: list[str] = field(default_factory=list)
    """Joints that are not motors (free, ball, or without an actuator)."""

    def joint(self, name: str) -> JointInfo:
        for info in self.joints:
            if info.name == name:
                return info
        raise BodyError(
            f"body '{self.name}' has no motor '{name}'{did_you_mean(name, [j.name for j in self.joints])}"
        )


def resolve_path(name_or_path: str) -> tuple[str, Path]:
    """``atlas`` → the shipped ``mhbp/body/atlas.xml``; a bare name ``x`` → ``mhbp/body/body_x.xml`` if present; else a path."""
    candidates: list[Path] = []
    if "/" not in name_or_path and not name_or_path.endswith(".xml"):
        candidates = [BODIES_DIR / f"{name_or_path}.xml", BODIES_DIR / f"body_{name_or_path}.xml"]
        for path in candidates:
            if path.is_file():
                return name_or_path, path
    path = Path(name_or_path).expanduser()
    kind = file_kind(path)
    if kind is not None and kind != "a regular file":
        raise BodyError(f"body '{name_or_path}' is {kind}, not an MJCF file", hint="give 'atlas' or the path of an MJCF .xml file")
    if not path.is_file():
        tried = ", ".join(str(p) for p in [*candidates, path])
        raise BodyError(
            f"body '{name_or_path}' not found (looked at {tried})",
            hint="give 'atlas' or the path of an MJCF .xml file",
        )
    return path.stem, path


def load_body(name_or_path: str = "atlas") -> Body:
    """Load an MJCF body by name (``atlas``) or path and discover its motors and sensors."""
    name, path = resolve_path(name_or_path)
    raw = path.read_bytes()
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise BodyError(f"MJCF file {path} cannot be loaded: {' '.join(str(exc).split())}") from None  # MuJoCo's text spans lines
    data = mujoco.MjData(model)
    body = discover(name, path, hashlib.sha256(raw).hexdigest(), model, data)
    return body


def discover(name: str, path: Path, sha256: str, model: mujoco.MjModel, data: mujoco.MjData) -> Body:
    """Find motors, actuators, sensors, sites and cameras of a compiled model."""
    key_qpos = _default_qpos(model)
    actuators: list[ActuatorInfo] = []
    driver: dict[int, tuple[int, str]] = {}  # joint id -> (actuator id, drive)
    for a in range(model.nu):
        kind = _actuator_kind(model, a)
        trn = int(model.actuator_trntype[a])
        target_id = int(model.actuator_trnid[a, 0])
        on_joint = trn in _JOINT_TRN
        target = _name(model, mujoco.mjtObj.mjOBJ_JOINT, target_id) if on_joint else f"({_trn_name(trn)})"
        ctrlrange = tuple(float(v) for v in model.actuator_ctrlrange[a]) if model.actuator_ctrllimited[a] else None
        actuators.append(ActuatorInfo(_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a), target, kind, ctrlrange))
        if not on_joint or kind == "other" or model.actuator_gear[a, 0] == 0:
            continue
        if int(model.jnt_type[target_id]) not in _MOVING_JOINTS:
            continue
        drive = "position" if kind == "position" else "pd"
        if target_id not in driver or (drive == "position" and driver[target_id][1] == "pd"):
            driver[target_id] = (a, drive)

    joints: list[JointInfo] = []
    other: list[str] = []
    for j in range(model.njnt):
        jname = _name(model, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
        if j not in driver:
            other.append(jname)
            continue
        a, drive = driver[j]
        hinge = int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_HINGE)
        if model.jnt_limited[j]:
            lo, hi = (float(v) for v in model.jnt_range[j])
        elif drive == "position" and model.actuator_ctrllimited[a]:
            lo, hi = (float(v) for v in model.actuator_ctrlrange[a])
        else:
            lo, hi = (-math.pi, math.pi) if hinge else (-1.0, 1.0)
        adr = int(model.jnt_qposadr[j])
        default = float(np.clip(key_qpos[adr], lo, hi))
        joints.append(
            JointInfo(jname, "hinge" if hinge else "slide", (lo, hi), default, adr,
                      int(model.jnt_dofadr[j]), actuators[a].name, drive, a)
        )
    if not joints:
        raise BodyError(
            f"body '{name}' ({path}) has nothing the controller can drive: no position actuator or torque "
            f"motor on a hinge or slide joint ({model.nu} actuators, {model.njnt} joints)",
            hint="add <position joint=…/> or <motor joint=…/> actuators to the MJCF file",
        )

    sensors: dict[str, SensorInfo] = {}
    for s in range(model.nsensor):
        sname = _name(model, mujoco.mjtObj.mjOBJ_SENSOR, s) or f"sensor{s}"
        kind = mujoco.mjtSensor(model.sensor_type[s]).name.removeprefix("mjSENS_").lower()
        sensors[sname] = SensorInfo(sname, kind, int(model.sensor_dim[s]), int(model.sensor_adr[s]))
    cameras = [_name(model, mujoco.mjtObj.mjOBJ_CAMERA, c) or f"camera{c}" for c in range(model.ncam)]
    for cam in cameras:
        if cam not in sensors:
            sensors[cam] = SensorInfo(cam, "camera", CAMERA_GRID[0] * CAMERA_GRID[1])
    sites = [_name(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in range(model.nsite)]
    return Body(name, path, sha256, model, data, joints, actuators, sensors,
                [s for s in sites if s], cameras, other)


def _default_qpos(model: mujoco.MjModel) -> np.ndarray:
    for k in range(model.nkey):
        if _name(model, mujoco.mjtObj.mjOBJ_KEY, k) == DEFAULT_KEYFRAME:
            return np.array(model.key_qpos[k])
    return np.array(model.qpos0)


def _actuator_kind(model: mujoco.MjModel, a: int) -> str:
    gain = model.actuator_gainprm[a]
    bias = model.actuator_biasprm[a]
    fixed = int(model.actuator_gaintype[a]) == int(mujoco.mjtGain.mjGAIN_FIXED)
    if int(model.actuator_dyntype[a]) != int(mujoco.mjtDyn.mjDYN_NONE) or not fixed:
        return "other"
    bias_type = int(model.actuator_biastype[a])
    if bias_type == int(mujoco.mjtBias.mjBIAS_NONE):
        return "motor"
    if (bias_type == int(mujoco.mjtBias.mjBIAS_AFFINE) and gain[0] > 0
            and bias[0] == 0 and math.isclose(bias[1], -gain[0])):
        return "position"
    return "other"


def _trn_name(trn: int) -> str:
    return mujoco.mjtTrn(trn).name.removeprefix("mjTRN_").lower()


def _name(model: mujoco.MjModel, objtype: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(model, objtype, i) or ""
