"""Reading a sensor device into named perception values (what ``function_0003`` records).

* A MuJoCo sensor of dimension 1 gives one value named after the sensor (``DistanceSensor``);
  dimension 3 gives ``.x .y .z`` (``Gps.x``); a quaternion (``framequat``, ``ballquat``) gives
  ``.w .x .y .z``; other dimensions give ``.0 .1 …``.
* A camera is rendered at :data:`CAMERA_SIZE` and summarised as the mean grey intensity (0…1)
  of each cell of a :data:`CAMERA_GRID` grid, named ``<camera>.r<row>c<col>``. The raw picture
  is never stored.

Readings are taken after ``mj_forward`` on the current state, which recomputes the derived
quantities without changing the state (position, velocity, controls, warm start), so a reading
does not disturb the simulation.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from mhbp.body.model import CAMERA_GRID, Body, SensorInfo

CAMERA_SIZE = (48, 64)
"""Height, width in pixels of the picture a camera reading summarises."""

_QUAT_KINDS = {"framequat", "ballquat"}


def channels(info: SensorInfo) -> list[str]:
    """The perception names one reading of ``info`` gives, in order."""
    if info.kind == "camera":
        rows, cols = CAMERA_GRID
        return [f"{info.name}.r{r}c{c}" for r in range(rows) for c in range(cols)]
    if info.dim == 1:
        return [info.name]
    if info.kind in _QUAT_KINDS and info.dim == 4:
        return [f"{info.name}.{a}" for a in "wxyz"]
    if info.dim == 3:
        return [f"{info.name}.{a}" for a in "xyz"]
    return [f"{info.name}.{i}" for i in range(info.dim)]


def read(body: Body, info: SensorInfo, camera_picture: Callable[[str], np.ndarray]) -> list[tuple[str, float]]:
    """``(name, value)`` pairs for one reading of a sensor device."""
    names = channels(info)
    if info.kind == "camera":
        return list(zip(names, grid_means(camera_picture(info.name)), strict=True))
    mujoco.mj_forward(body.model, body.data)
    values = body.data.sensordata[info.adr: info.adr + info.dim]
    return [(n, float(v)) for n, v in zip(names, values, strict=True)]


def grid_means(rgb: np.ndarray) -> list[float]:
    """Mean grey intensity in [0, 1] of each grid cell, row by row."""
    grey = rgb.astype(np.float64).mean(axis=2) / 255.0
    rows, cols = CAMERA_GRID
    out: list[float] = []
    for band in np.array_split(grey, rows, axis=0):
        for cell in np.array_split(band, cols, axis=1):
            out.append(float(cell.mean()))
    return out
