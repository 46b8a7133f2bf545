"""Offscreen pictures of a body: for ``mhbp body render`` and for reading the eye cameras.

No display is needed: the GL context is OSMesa (Debian ``libosmesa6``) or EGL, chosen by
``MUJOCO_GL`` (``osmesa`` / ``egl``) or, when unset, the first of the two that works. Without
any offscreen GL the first render raises one :class:`BodyError` saying what to install.

Two looks (``quality``): ``high`` is the model's own visual settings (what ``mhbp body render``
and the eye cameras use); ``fast`` (videos by default) turns off multisampling, shadows and
reflections. On a software renderer (OSMesa or EGL on llvmpipe) multisampling is most of a frame's
cost: at 640x480 about 64 ms of CPU with it and 23 ms without (``bench/render_speed.py``).
"""

from __future__ import annotations

import os
import struct
import time
import zlib
from pathlib import Path

import mujoco
import numpy as np

from mhbp.errors import BodyError

_BACKENDS = ("osmesa", "egl")
QUALITIES = ("fast", "high")
"""``fast``: no multisampling, shadows or reflections; ``high``: the model's own visual settings."""


def _gl_context(width: int, height: int):  # noqa: ANN202 - mujoco's GLContext classes share no base
    wanted = os.environ.get("MUJOCO_GL", "").strip().lower()
    order = (wanted,) if wanted in _BACKENDS else _BACKENDS
    problems = []
    for backend in order:
        try:
            if backend == "osmesa":
                os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
                from mujoco.osmesa import GLContext  # deferred: the OpenGL backend is chosen at run time
            else:
                os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
                from mujoco.egl import GLContext  # deferred: the OpenGL backend is chosen at run time
            ctx = GLContext(width, height)
            ctx.make_current()
            return ctx
        except Exception as exc:  # noqa: BLE001 - any failure means "this backend is unusable"
            problems.append(f"{backend}: {type(exc).__name__}: {exc}")
    raise BodyError(
        "no offscreen OpenGL for rendering (" + "; ".join(problems) + ")",
        hint="install Debian's libosmesa6 (apt-get install -y libosmesa6) and set MUJOCO_GL=osmesa, or use MUJOCO_GL=egl",
    )


class OffscreenRenderer:
    """Renders RGB pictures of a model's state into numpy arrays (rows top to bottom)."""

    def __init__(self, model: mujoco.MjModel, width: int, height: int, *, font_scale: int = 100,
                 quality: str = "high") -> None:
        if quality not in QUALITIES:
            raise BodyError(f"quality {quality!r} is not one of {', '.join(QUALITIES)}")
        max_w, max_h = model.vis.global_.offwidth, model.vis.global_.offheight
        if width > max_w or height > max_h:
            raise BodyError(
                f"picture {width}x{height} is larger than the model's offscreen buffer {max_w}x{max_h}",
                hint="ask for a smaller --width/--height, or raise <visual><global offwidth offheight> in the MJCF",
            )
        self.model, self.width, self.height = model, width, height
        self._ctx = _gl_context(width, height)
        samples = int(model.vis.quality.offsamples)
        if quality == "fast":
            model.vis.quality.offsamples = 0  # read once, when the context's buffers are made
        try:
            self._con = mujoco.MjrContext(model, mujoco.mjtFontScale(font_scale))
        finally:
            model.vis.quality.offsamples = samples
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scene = mujoco.MjvScene(model, maxgeom=2000)
        if quality == "fast":
            self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._pixels = np.empty((height, width, 3), dtype=np.uint8)
        self._opt = mujoco.MjvOption()
        self._opt.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0  # rays would show in the eye cameras
        self._pert = mujoco.MjvPerturb()
        self._rect = mujoco.MjrRect(0, 0, width, height)

    @property
    def char_widths(self) -> list[int]:
        """Pixel width of each ASCII character of the overlay's font (index = code point)."""
        return [int(w) for w in self._con.charWidth]

    def render(self, data: mujoco.MjData, camera: str | mujoco.MjvCamera,
               overlay: tuple[str, str] | None = None, *, out: np.ndarray | None = None,
               costs: dict[str, float] | None = None) -> np.ndarray:
        """An ``(height, width, 3)`` uint8 picture from a named model camera or a free camera
        (written into ``out`` when given); ``overlay`` is MuJoCo's two-column text (labels, values)
        drawn in the top-left corner. ``costs`` (for profiling) gets the CPU seconds of this process
        (its GL threads too) added per stage: ``scene``, ``render``, ``overlay``, ``read`` (which
        includes the rasterizing OpenGL defers until the pixels are read) and ``copy``."""
        clock = time.process_time if costs is not None else None
        marks = [clock()] if clock is not None else []
        self._ctx.make_current()
        if isinstance(camera, str):
            cam = mujoco.MjvCamera()
            cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            cam.fixedcamid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
            if cam.fixedcamid < 0:
                raise BodyError(f"the model has no camera '{camera}'")
        else:
            cam = camera
        mujoco.mjv_updateScene(self.model, data, self._opt, self._pert, cam, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        if clock is not None:
            marks.append(clock())
        mujoco.mjr_render(self._rect, self._scene, self._con)
        if clock is not None:
            marks.append(clock())
        if overlay is not None:
            mujoco.mjr_overlay(mujoco.mjtFont.mjFONT_NORMAL, mujoco.mjtGridPos.mjGRID_TOPLEFT, self._rect,
                               overlay[0], overlay[1], self._con)
        if clock is not None:
            marks.append(clock())
        mujoco.mjr_readPixels(self._pixels, None, self._rect, self._con)
        if clock is not None:
            marks.append(clock())
        if out is None:
            out = np.flipud(self._pixels).copy()
        else:
            np.copyto(out, self._pixels[::-1])  # OpenGL's rows run bottom to top
        if costs is not None and clock is not None:
            marks.append(clock())
            for stage, start, end in zip(("scene", "render", "overlay", "read", "copy"), marks, marks[1:]):
                costs[stage] = costs.get(stage, 0.0) + end - start
        return out

    def close(self) -> None:
        if self._ctx is not None:
            self._con.free()
            self._ctx.free()
            self._ctx = None

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def overview_camera(model: mujoco.MjModel, data: mujoco.MjData, root_body: int = 1) -> mujoco.MjvCamera:
    """A free camera looking at the whole body from the front-left, slightly above."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    body = min(root_body, model.nbody - 1)
    cam.lookat[:] = data.subtree_com[body] if model.nbody > 1 else model.stat.center
    cam.distance = 1.6 * float(model.stat.extent)
    cam.azimuth = 150.0
    cam.elevation = -12.0
    return cam


def png_bytes(rgb: np.ndarray) -> bytes:
    """Encode an ``(h, w, 3)`` uint8 array as a PNG file."""
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[row].tobytes() for row in range(height))

    def chunk(tag: bytes, payload: bytes) -> bytes:
        return struct.pack(">I", len(payload)) + tag + payload + struct.pack(">I", zlib.crc32(tag + payload))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")


def write_png(path: Path, rgb: np.ndarray) -> None:
    """Write atomically: a temporary file renamed into place, so no partial picture is left."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(png_bytes(rgb))
    os.replace(tmp, path)
