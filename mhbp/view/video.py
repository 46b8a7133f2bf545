"""Render a re-simulated run offscreen and encode it: H.264 MP4, or an animated GIF preview.

Rendering is MuJoCo's own (:class:`mhbp.body.render.OffscreenRenderer`: OSMesa or EGL, chosen
as ``MUJOCO_GL`` says or the first that works), with MuJoCo's text overlay (``mjr_overlay``)
showing :class:`mhbp.view.overlay.OverlayState`. :func:`plan_frames` decides what each frame
shows in frame order (the free camera follows the body); the frames are then drawn by several
processes at once (:mod:`mhbp.view.pool`, one per core by default), ``fast`` by default (no
multisampling, shadows or reflections; ``quality="high"`` is the body's own look), and the same
frames come out whatever the number of processes. Encoding pipes the raw RGB frames, in order,
into the ffmpeg binary that ``imageio-ffmpeg`` ships (no system ffmpeg needed) while the next ones
are drawn: ``libx264`` at a fixed quality, preset and thread count, bit-exact flags and no
metadata, so the same frames give the same file; a GIF goes through ffmpeg's palette filters.

The output is written to a hidden temporary file beside it (``.NAME.partial``) and renamed only
when ffmpeg finished cleanly; an error or Ctrl-C kills ffmpeg and deletes the temporary file, so
no half-written video is ever left under the asked name.
"""

from __future__ import annotations

import os
import re
import subprocess
import tempfile
from collections.abc import Callable, Iterator
from contextlib import closing
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import mujoco
import numpy as np

from mhbp.body.render import QUALITIES
from mhbp.errors import ViewError, did_you_mean
from mhbp.outputs import hidden_partial
from mhbp.view.frames import Resim, pose_data
from mhbp.view.overlay import OverlayTrack
from mhbp.view.pool import FramePlan, RenderPool, default_workers, render_frames
from mhbp.view.target import check_target, writing_error

FREE_CAMERA = "free"
MP4_CRF = 23
X264_THREADS = 2
"""Fixed so the encoded bytes do not depend on the machine's core count."""
X264_PRESETS = {"fast": "veryfast", "high": "medium"}
"""The encoder's effort for each look: ``veryfast`` takes about 3 ms of CPU a 640x480 frame, ``medium`` 5."""


def parse_size(text: str, *, even: bool = True) -> tuple[int, int]:
    """``"640x480"`` → ``(640, 480)``; 16–4096 pixels a side, even for H.264 (``even``)."""
    match = re.fullmatch(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*", str(text))
    if match is None:
        raise ViewError(f"--size {text!r} is not WIDTHxHEIGHT", hint="e.g. --size 640x480")
    width, height = int(match[1]), int(match[2])
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise ViewError(f"--size {width}x{height} must be 16 to 4096 pixels a side")
    if even and (width % 2 or height % 2):
        raise ViewError(f"--size {width}x{height}: H.264 needs an even width and height",
                        hint=f"e.g. --size {width + width % 2}x{height + height % 2}")
    return width, height


def check_camera(model: mujoco.MjModel, camera: str) -> str:
    """``free`` or the name of one of the model's cameras, else :class:`ViewError`."""
    if camera == FREE_CAMERA:
        return camera
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_CAMERA, c) or "" for c in range(model.ncam)]
    if camera not in names:
        raise ViewError(
            f"--camera {camera!r}: the body has no such camera{did_you_mean(camera, names)}",
            hint=f"use 'free' (an outside view) or one of: {', '.join(n for n in names if n) or 'none'}",
        )
    return camera


@dataclass
class VideoResult:
    path: Path
    frames: int
    size: tuple[int, int]
    fps: float
    gif: bool


class Encoder:
    """ffmpeg fed raw RGB frames on stdin; :meth:`finish` renames the result into place."""

    def __init__(self, out: Path, size: tuple[int, int], fps: float, *, gif: bool = False, preset: str = "medium") -> None:
        # deferred: the ffmpeg binary package only when a video is written
        import imageio_ffmpeg

        self.out, self.size, self.gif = check_target(Path(out), example="run.gif" if gif else "run.mp4"), size, gif
        self.partial = hidden_partial(self.out)  # claimed by the caller (mhbp.outputs), or made by ffmpeg; written in place
        width, height = size
        try:
            ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
        except RuntimeError as exc:  # a platform imageio-ffmpeg ships no binary for, and none on PATH
            raise ViewError(f"no ffmpeg to encode {self.out}: {exc}",
                            hint="install ffmpeg, or set IMAGEIO_FFMPEG_EXE to an ffmpeg binary") from None
        cmd = [ffmpeg, "-hide_banner", "-loglevel", "error", "-y",
               "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", _rate(fps), "-i", "-", "-an"]
        if gif:
            cmd += ["-filter_complex", "split[a][b];[a]palettegen=stats_mode=full[p];[b][p]paletteuse=dither=bayer:bayer_scale=3",
                    "-loop", "0", "-f", "gif"]
        else:
            cmd += ["-c:v", "libx264", "-preset", preset, "-crf", str(MP4_CRF), "-pix_fmt", "yuv420p",
                    "-threads", str(X264_THREADS), "-movflags", "+faststart", "-f", "mp4"]
        cmd += ["-map_metadata", "-1", "-fflags", "+bitexact", "-flags:v", "+bitexact", str(self.partial)]
        self._stderr = tempfile.TemporaryFile()
        # a session of its own: Ctrl-C reaches only this process, which then stops ffmpeg and cleans up
        self._proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                      stderr=self._stderr, start_new_session=True)
        self.frames = 0

    def write(self, rgb: np.ndarray) -> None:
        if rgb.shape != (self.size[1], self.size[0], 3) or rgb.dtype != np.uint8:
            raise ValueError(f"frame of shape {rgb.shape} {rgb.dtype}, expected {(self.size[1], self.size[0], 3)} uint8")
        assert self._proc.stdin is not None
        try:
            self._proc.stdin.write(np.ascontiguousarray(rgb).data)
        except BrokenPipeError:
            raise ViewError(f"ffmpeg stopped while writing {self.out}: {self._error_text()}") from None
        self.frames += 1

    def finish(self) -> None:
        assert self._proc.stdin is not None
        self._proc.stdin.close()
        code = self._proc.wait()
        if code != 0 or not self.partial.is_file():
            message = f"ffmpeg could not write {self.out} (exit {code}): {self._error_text()}"
            self.abort()
            raise ViewError(message)
        try:
            os.replace(self.partial, self.out)
        except OSError as exc:
            self.abort()
            raise writing_error(self.out, exc) from None
        self._stderr.close()

    def abort(self) -> None:
        """Stop ffmpeg and delete the temporary file (after an error or Ctrl-C)."""
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        for stream in (self._proc.stdin,):
            try:
                if stream is not None:
                    stream.close()
            except OSError:
                pass
        try:
            self.partial.unlink(missing_ok=True)
        except OSError:  # a folder that does not take it never held it
            pass
        self._stderr.close()

    def _error_text(self) -> str:
        self._stderr.seek(0)
        text = " ".join(self._stderr.read().decode(errors="replace").split())
        return text[-400:] or "no message"

    def __enter__(self) -> Encoder:
        return self

    def __exit__(self, kind: object, exc: object, tb: object) -> None:
        if kind is not None:
            self.abort()


def _rate(fps: float) -> str:
    return str(Fraction(fps).limit_denominator(1001))


def framing_camera(model: mujoco.MjModel, data: mujoco.MjData, aspect: float = 4 / 3) -> mujoco.MjvCamera:
    """A free camera from the front-left, slightly above, that frames the body (not the floor) at
    pose ``data``: the bounding box of the geoms of every body but the world fills about 70% of
    the picture's height, placed right of the middle and a little low, clear of the text overlay
    in the top-left corner (``aspect`` = width / height)."""
    geoms = [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) > 0]
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.azimuth, cam.elevation = 150.0, -12.0
    if not geoms:
        cam.lookat[:] = model.stat.center
        cam.distance = 1.6 * float(model.stat.extent)
        return cam
    radius = np.array([float(model.geom_rbound[g]) for g in geoms])[:, None]
    points = np.array([data.geom_xpos[g] for g in geoms])
    lo, hi = (points - radius).min(axis=0), (points + radius).max(axis=0)
    half_h = np.tan(np.deg2rad(float(model.vis.global_.fovy)) / 2)
    cam.distance = float(max(hi - lo)) / 0.7 / (2 * half_h)
    az, el = np.deg2rad(cam.azimuth), np.deg2rad(cam.elevation)
    right = np.array((np.sin(az), -np.cos(az), 0.0))
    up = np.array((-np.sin(el) * np.cos(az), -np.sin(el) * np.sin(az), np.cos(el)))
    view_h = 2 * cam.distance * half_h  # the picture's height and width at the body's distance
    cam.lookat[:] = (lo + hi) / 2 - right * 0.18 * view_h * aspect + up * 0.06 * view_h
    return cam


def font_scale_for(height: int) -> int:
    """MuJoCo's overlay font scale for a picture ``height`` pixels tall (50, 100 or 150)."""
    return 50 if height < 600 else 100 if height < 1200 else 150


def plan_frames(resim: Resim, size: tuple[int, int], camera: str = FREE_CAMERA, *, overlay: bool = True,
                quality: str = "fast") -> FramePlan:
    """What every frame of ``resim`` shows: the pose, where the camera looks (a free camera follows
    the body, frame after frame) and the overlay's values, decided here in frame order."""
    model = resim.body.model
    check_camera(model, camera)
    check_quality(quality)
    width, height = size
    # the picture may be larger than the model's own offscreen buffer: this model only renders
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    values = None
    if overlay:
        track = OverlayTrack.from_header(resim.events, resim.header)
        values = [track.at(resim.clock.time_of(k)).values for k in range(resim.frames)]
    lookat, distance, azimuth, elevation = None, 0.0, 0.0, 0.0
    if camera == FREE_CAMERA:
        data = mujoco.MjData(model)
        view = framing_camera(model, pose_data(model, resim.qpos[0], data), width / height)
        follow = Follower(model, data, view)
        lookat = np.empty((resim.frames, 3))
        for k in range(resim.frames):
            follow.update(pose_data(model, resim.qpos[k], data))
            lookat[k] = view.lookat
        distance, azimuth, elevation = float(view.distance), float(view.azimuth), float(view.elevation)
    return FramePlan(model, size, np.asarray(resim.qpos), camera, lookat, distance, azimuth, elevation, values,
                     font_scale_for(height), quality)


def check_quality(quality: str) -> str:
    if quality not in QUALITIES:
        raise ViewError(f"--quality {quality!r} is not one of {', '.join(QUALITIES)}{did_you_mean(quality, QUALITIES)}",
                        hint="'fast' (no multisampling, shadows or reflections) or 'high' (the body's own look)")
    return quality


def frame_pictures(resim: Resim, size: tuple[int, int], camera: str = FREE_CAMERA, *, overlay: bool = True,
                   quality: str = "fast", workers: int | None = None,
                   pool: RenderPool | None = None) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(k, rgb)`` for every frame of ``resim`` in order: the pose rendered offscreen, with
    the overlay, by ``pool`` (started earlier) or else ``workers`` processes (default: one per
    core). ``rgb`` is valid until the next frame."""
    plan = plan_frames(resim, size, camera, overlay=overlay, quality=quality)
    frames = pool.frames(plan) if pool is not None else render_frames(plan, default_workers() if workers is None else workers)
    with closing(frames):
        yield from frames


class Follower:
    """Keeps a free camera on a body that walks, falls or drifts away: the camera moves only when the
    body's centre of mass is farther than a dead zone (15% of the body's size) from where the camera
    first saw it, and then just enough to bring it back to the zone's edge. Small motions (an arm)
    never move the camera, so frames where the body rests stay identical; the same frames always give
    the same camera path."""

    DEAD_ZONE = 0.15

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, camera: mujoco.MjvCamera) -> None:
        self.camera = camera
        self.root = 1 if model.nbody > 1 else 0
        self.offset = np.array(camera.lookat) - np.array(data.subtree_com[self.root])
        self.zone = self.DEAD_ZONE * float(camera.distance) * 0.7 * 2 * np.tan(np.deg2rad(float(model.vis.global_.fovy)) / 2)

    def update(self, data: mujoco.MjData) -> None:
        target = np.array(data.subtree_com[self.root]) + self.offset
        delta = target - np.array(self.camera.lookat)
        far = float(np.linalg.norm(delta))
        if far > self.zone:
            self.camera.lookat[:] = np.array(self.camera.lookat) + delta * (1.0 - self.zone / far)


def render_video(
    resim: Resim,
    out: Path,
    *,
    size: tuple[int, int] = (640, 480),
    camera: str = FREE_CAMERA,
    gif: bool = False,
    overlay: bool = True,
    quality: str = "fast",
    workers: int | None = None,
    pool: RenderPool | None = None,
    on_frame: Callable[[int], None] | None = None,
) -> VideoResult:
    """Render every frame of ``resim`` (with ``pool``, else ``workers`` processes, default one per
    core) and encode it into ``out`` (MP4, or GIF with ``gif``) while the next frames are drawn."""
    check_camera(resim.body.model, camera)
    check_quality(quality)
    pictures = frame_pictures(resim, size, camera, overlay=overlay, quality=quality, workers=workers, pool=pool)
    with Encoder(out, size, resim.clock.fps, gif=gif, preset=X264_PRESETS[quality]) as encoder, closing(pictures):
        for k, rgb in pictures:
            encoder.write(rgb)
            if on_frame is not None:
                on_frame(k)
        encoder.finish()
    return VideoResult(Path(out), encoder.frames, size, resim.clock.fps, gif)
