"""Re-simulate a run from its log and keep the body's pose at every frame of a video or view.

Frame times are simulation times: frame ``k`` shows the instant ``from + k * speed / fps``
(seconds), for ``k < count`` with ``count = floor((to - from) * fps / speed)`` — ``fps × seconds``
frames at ``--speed 1``. The re-simulation is :func:`mhbp.replay.run.replay` (every event is
checked against the log, so the motion is the recorded one; it writes no graph and needs no Neo4j)
with a physics-step observer that
copies ``qpos`` at the first physics step at or after each frame time. Frame 0 at ``t = 0`` is
the body's initial pose (what the controller sets up before the first step).

A frame is only ``(t_ns, qpos)``; :func:`pose_data` turns one back into an ``MjData`` with every
body's world pose, for rendering or for Foxglove transforms.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from mhbp.body import load_body
from mhbp.body.controller import Controller
from mhbp.errors import ReplayMismatchError, ViewError
from mhbp.replay.run import preflight, replay
from recorders.events import Event, RunEnded, RunStarted
from recorders.reader import open_log

NS = 1_000_000_000


@dataclass(frozen=True)
class FrameClock:
    """When each frame is taken, in simulation nanoseconds."""

    fps: float
    speed: float
    start_ns: int
    count: int

    def time_of(self, k: int) -> int:
        return self.start_ns + round(k * self.speed * NS / self.fps)

    @property
    def times(self) -> list[int]:
        return [self.time_of(k) for k in range(self.count)]

    @classmethod
    def for_run(cls, run_ns: int, *, fps: float = 30.0, speed: float = 1.0,
                t_from: float | None = None, t_to: float | None = None) -> FrameClock:
        """The frames of a run of ``run_ns`` between ``t_from`` and ``t_to`` seconds (default: all of it)."""
        for name, value in (("--fps", fps), ("--speed", speed)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ViewError(f"{name} {value!r} must be a positive number")
        if fps > 240:
            raise ViewError(f"--fps {fps:g} is more than 240 frames per second", hint="use e.g. --fps 30")
        run_s = run_ns / NS
        start = 0.0 if t_from is None else t_from
        end = run_s if t_to is None else t_to
        for name, value in (("--from", start), ("--to", end)):
            if not math.isfinite(value) or value < 0:
                raise ViewError(f"{name} {value!r} must be a number of simulated seconds >= 0")
        if start >= run_s:
            raise ViewError(f"--from {start:g} s is not before the end of the run ({run_s:g} s)",
                            hint=f"choose a time between 0 and {run_s:g}")
        end = min(end, run_s)
        if end <= start:
            raise ViewError(f"--to {end:g} s must be after --from {start:g} s")
        count = math.floor((end - start) * fps / speed + 1e-9)
        if count < 1:
            raise ViewError(f"{end - start:g} s at --fps {fps:g} and --speed {speed:g} makes no frame",
                            hint="choose a longer --from/--to window or a lower --speed")
        return cls(float(fps), float(speed), round(start * NS), count)


class FrameSampler:
    """A physics-step observer: copies ``qpos`` at the first step at or after each frame time."""

    def __init__(self, clock: FrameClock, initial_qpos: np.ndarray,
                 on_frame: Callable[[int, int, np.ndarray], None] | None = None) -> None:
        self.clock = clock
        self.times: list[int] = []
        self.qpos: list[np.ndarray] = []
        self.on_frame = on_frame
        self._next_t = clock.time_of(0)
        self._take(0, initial_qpos)

    @property
    def done(self) -> bool:
        return len(self.qpos) >= self.clock.count

    def on_physics_step(self, controller: Any) -> None:
        self._take(controller.time_ns, controller.body.data.qpos)

    def _take(self, t_ns: int, qpos: np.ndarray) -> None:
        while not self.done and t_ns >= self._next_t:
            k = len(self.qpos)
            self.times.append(t_ns)
            self.qpos.append(np.array(qpos, dtype=np.float64))
            if self.on_frame is not None:
                self.on_frame(k, t_ns, self.qpos[-1])
            self._next_t = self.clock.time_of(k + 1)


@dataclass
class Resim:
    """A re-simulated run: its log's events, the body (a fresh, unmodified model) and the frames."""

    path: Path
    header: RunStarted
    events: list[Event]
    body: Any
    clock: FrameClock
    times_ns: list[int]
    """The simulation time each frame was actually taken at (a whole physics step)."""
    qpos: np.ndarray
    """``(frames, nq)``."""
    notes: list[str] = field(default_factory=list)

    @property
    def frames(self) -> int:
        return len(self.times_ns)


def run_length_ns(header: RunStarted, events: list[Event]) -> int:
    """How long the run lasted: its ``RunEnded`` time, else (a truncated log) its last event's."""
    if len(events) > 1 and isinstance(events[-1], RunEnded):
        return events[-1].t_ns
    return max(e.t_ns for e in events) if events else 0


def initial_qpos(body: Any, config: Any) -> np.ndarray:
    """The body's pose before the first physics step of a run (keyframe ``default`` or ``qpos0``)."""
    controller = Controller(body, config)
    return np.array(controller.body.data.qpos)


def resimulate(
    path: Path,
    *,
    fps: float = 30.0,
    speed: float = 1.0,
    t_from: float | None = None,
    t_to: float | None = None,
    on_frame: Callable[[int, int, np.ndarray], None] | None = None,
    on_start: Callable[[FrameClock], None] | None = None,
) -> Resim:
    """Replay the log at ``path`` and keep the frames of ``--from/--to`` at ``fps`` and ``speed``.

    Raises :class:`ReplayMismatchError` when the log does not replay (other package versions or
    body, or a divergence: then the motion would not be the recorded one)."""
    path = Path(path)
    reader = open_log(path)
    header = reader.header
    events = list(reader.events())  # header first
    config, _ = preflight(header, str(path))
    run_ns = run_length_ns(header, events)
    if run_ns <= 0:
        what = "only its header" if len(events) <= 1 else f"{len(events)} events, all at 0 s"
        raise ViewError(f"{path} holds no simulated time ({what}): there is nothing to show",
                        hint="the log may be truncated; see 'mhbp log info' on it, or record the run again")
    clock = FrameClock.for_run(run_ns, fps=fps, speed=speed, t_from=t_from, t_to=t_to)
    if on_start is not None:
        on_start(clock)
    sampler = FrameSampler(clock, initial_qpos(load_body(config.body.path), config), on_frame)
    result = replay(path, observers=[sampler], memory="inproc")
    if result.difference is not None:
        d = result.difference
        raise ReplayMismatchError(
            f"cannot show {path}: its re-simulation diverged from the log at event {d.index} ({d.kind}), "
            f"field {d.field}, so the motion would not be the recorded one",
            hint="run 'mhbp replay' on it for details; re-record the log with this version of mHBP",
        )
    notes = list(result.notes)
    if len(sampler.qpos) < clock.count:
        notes.append(f"the simulation ended at {result.events[-1].t_ns / NS:.3f} s: {len(sampler.qpos)} of "
                     f"{clock.count} frames")
    return Resim(path, header, events, load_body(config.body.path), clock, sampler.times,
                 np.array(sampler.qpos), notes)


def pose_data(model: mujoco.MjModel, qpos: np.ndarray, data: mujoco.MjData | None = None) -> mujoco.MjData:
    """``data`` (or a new ``MjData``) at pose ``qpos`` with positions computed (``mj_forward``)."""
    data = mujoco.MjData(model) if data is None else data
    data.qpos[:] = qpos
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    return data
