"""A MuJoCo model as Foxglove messages: a frame per body, scene primitives for its geoms.

* Frames: body ``i`` is the frame named after it (``body<i>`` when unnamed), a child of
  ``world``; its :class:`foxglove.messages.FrameTransform` is the body's world pose
  (``xpos``, ``xquat``) at that instant.
* Scene: one :class:`~foxglove.messages.SceneEntity` per body, attached to (``frame_locked`` on)
  the body's frame, holding the body's visible geoms (groups 0–2, not fully transparent) at
  their pose in the body: boxes as cubes, spheres and ellipsoids as spheres, cylinders as
  cylinders, capsules as a cylinder with two spheres, planes as a thin square (10 m where the
  model says infinite), and meshes (or anything else) as the box that bounds them.
"""

from __future__ import annotations

import mujoco
import numpy as np
from foxglove import messages as fm

WORLD = "world"
VISIBLE_GROUPS = 3
"""Geom groups 0, 1 and 2 are the ones MuJoCo's viewer shows by default."""
PLANE_HALF = 10.0
PLANE_THICKNESS = 0.002


def timestamp(t_ns: int) -> fm.Timestamp:
    return fm.Timestamp(sec=t_ns // 1_000_000_000, nsec=t_ns % 1_000_000_000)


def frame_names(model: mujoco.MjModel) -> list[str]:
    """The Foxglove frame id of every body (index = body id; ``world`` for body 0), unique."""
    names = [WORLD]
    seen = {WORLD}
    for b in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"
        if name in seen:
            name = f"{name}#{b}"
        seen.add(name)
        names.append(name)
    return names


def _quat(wxyz: np.ndarray) -> fm.Quaternion:
    w, x, y, z = (float(v) for v in wxyz)
    return fm.Quaternion(x=x, y=y, z=z, w=w)


def _vec(xyz: np.ndarray) -> fm.Vector3:
    return fm.Vector3(x=float(xyz[0]), y=float(xyz[1]), z=float(xyz[2]))


def _pose(pos: np.ndarray, quat: np.ndarray) -> fm.Pose:
    return fm.Pose(position=_vec(pos), orientation=_quat(quat))


def transforms(model: mujoco.MjModel, data: mujoco.MjData, t_ns: int, names: list[str] | None = None) -> fm.FrameTransforms:
    """The world pose of every body but the world itself (``data`` must have its kinematics computed)."""
    names = frame_names(model) if names is None else names
    stamp = timestamp(t_ns)
    return fm.FrameTransforms(transforms=[
        fm.FrameTransform(timestamp=stamp, parent_frame_id=WORLD, child_frame_id=names[b],
                          translation=_vec(data.xpos[b]), rotation=_quat(data.xquat[b]))
        for b in range(1, model.nbody)
    ])


def _rgba(model: mujoco.MjModel, g: int) -> np.ndarray:
    mat = int(model.geom_matid[g])
    rgba = np.array(model.geom_rgba[g])
    if mat >= 0 and np.allclose(rgba, (0.5, 0.5, 0.5, 1.0)):  # MuJoCo's default: the material decides
        rgba = np.array(model.mat_rgba[mat])
    return rgba


def _color(rgba: np.ndarray) -> fm.Color:
    r, g, b, a = (float(v) for v in rgba)
    return fm.Color(r=r, g=g, b=b, a=a)


def _offset(pos: np.ndarray, quat: np.ndarray, local: np.ndarray) -> np.ndarray:
    """``pos + R(quat) @ local``."""
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, np.asarray(local, dtype=np.float64), np.asarray(quat, dtype=np.float64))
    return np.asarray(pos) + out


def geom_primitives(model: mujoco.MjModel, g: int) -> dict[str, list]:
    """Foxglove primitives of geom ``g`` in its body's frame: ``{"cubes": [...], "spheres": [...], "cylinders": [...]}``."""
    kind = int(model.geom_type[g])
    size = np.array(model.geom_size[g])
    pos, quat = np.array(model.geom_pos[g]), np.array(model.geom_quat[g])
    color = _color(_rgba(model, g))
    out: dict[str, list] = {"cubes": [], "spheres": [], "cylinders": []}
    T = mujoco.mjtGeom
    if kind == T.mjGEOM_BOX:
        out["cubes"].append(fm.CubePrimitive(pose=_pose(pos, quat), size=_vec(2 * size), color=color))
    elif kind == T.mjGEOM_SPHERE:
        out["spheres"].append(fm.SpherePrimitive(pose=_pose(pos, quat), size=_vec(np.full(3, 2 * size[0])), color=color))
    elif kind == T.mjGEOM_ELLIPSOID:
        out["spheres"].append(fm.SpherePrimitive(pose=_pose(pos, quat), size=_vec(2 * size), color=color))
    elif kind in (T.mjGEOM_CYLINDER, T.mjGEOM_CAPSULE):
        radius, half = float(size[0]), float(size[1])
        out["cylinders"].append(fm.CylinderPrimitive(pose=_pose(pos, quat), size=_vec((2 * radius, 2 * radius, 2 * half)),
                                                     bottom_scale=1.0, top_scale=1.0, color=color))
        if kind == T.mjGEOM_CAPSULE:
            for sign in (-1.0, 1.0):
                end = _offset(pos, quat, np.array((0.0, 0.0, sign * half)))
                out["spheres"].append(fm.SpherePrimitive(pose=_pose(end, quat), size=_vec(np.full(3, 2 * radius)), color=color))
    elif kind == T.mjGEOM_PLANE:
        hx = float(size[0]) if size[0] > 0 else PLANE_HALF
        hy = float(size[1]) if size[1] > 0 else PLANE_HALF
        below = _offset(pos, quat, np.array((0.0, 0.0, -PLANE_THICKNESS / 2)))
        out["cubes"].append(fm.CubePrimitive(pose=_pose(below, quat), size=_vec((2 * hx, 2 * hy, PLANE_THICKNESS)), color=color))
    else:  # mesh, height field, SDF: the bounding box
        aabb = np.array(model.geom_aabb[g])
        center = _offset(pos, quat, aabb[:3])
        out["cubes"].append(fm.CubePrimitive(pose=_pose(center, quat), size=_vec(2 * aabb[3:]), color=color))
    return out


def visible_geoms(model: mujoco.MjModel) -> list[int]:
    return [g for g in range(model.ngeom)
            if int(model.geom_group[g]) < VISIBLE_GROUPS and _rgba(model, g)[3] > 0]


def scene_update(model: mujoco.MjModel, t_ns: int, names: list[str] | None = None) -> fm.SceneUpdate:
    """One entity per body that has visible geoms, locked to the body's frame."""
    names = frame_names(model) if names is None else names
    by_body: dict[int, dict[str, list]] = {}
    for g in visible_geoms(model):
        parts = geom_primitives(model, g)
        into = by_body.setdefault(int(model.geom_bodyid[g]), {"cubes": [], "spheres": [], "cylinders": []})
        for key, items in parts.items():
            into[key].extend(items)
    stamp = timestamp(t_ns)
    entities = [
        fm.SceneEntity(timestamp=stamp, frame_id=names[b], id=f"body/{names[b]}", frame_locked=True,
                       cubes=parts["cubes"], spheres=parts["spheres"], cylinders=parts["cylinders"])
        for b, parts in sorted(by_body.items())
    ]
    return fm.SceneUpdate(entities=entities)
