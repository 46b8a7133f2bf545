"""A video's frames drawn in parallel processes, each with its own OpenGL context.

A :class:`FramePlan` says everything a frame shows — the pose, where the camera looks, the overlay's
text — decided in frame order in the calling process, so any frame can be drawn by any process
and the pictures are the same however many draw them. :func:`render_frames` starts ``workers``
processes (:data:`WORKER_CODE` in fresh interpreters: no inherited GL state or threads, nothing of
the caller's ``__main__`` run again); worker ``i`` draws frames
``i, i + n, i + 2n, …`` into its slots of one shared buffer (a memfd, handed to the workers over
their sockets: no name that could be left behind) and says which slot holds which frame; the caller gets the
frames in order (to encode them while the next ones are drawn) and each slot goes back to its
worker once the caller is done with it.

Each worker's software rasterizer (llvmpipe) gets ``LP_NUM_THREADS`` = cores / workers unless
the environment sets it. Workers run in a session of their own, so Ctrl-C or a closed terminal
reaches only the calling process, which decides what an interruption means and kills them (a
worker whose caller died finds its pipe closed and ends).
"""

from __future__ import annotations

import contextlib
import mmap
import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import mhbp
from mhbp import errors
from mhbp.errors import MhbpError, ViewError

SLOTS = 3
"""Frames a worker may have drawn ahead of the caller."""
MAX_WORKERS = 8
OVERLAY_WIDTH = 0.6
"""Widest the text overlay gets, as a share of the picture's width (the body stands right of it)."""
WORKER_CODE = "import sys; sys.path.append(sys.argv[2]); from mhbp.view.pool import serve; serve(int(sys.argv[1]))"
"""What a rendering process runs (``python -c``): its connection's descriptor is ``argv[1]``; ``argv[2]``,
the folder this package was imported from, is a last resort for finding it."""
MIN_VALUE_CHARS = 24
"""In a small picture an overlay value's line may still hold this many digits (as far as the picture allows)."""


@dataclass(frozen=True)
class FramePlan:
    """What every frame of a video shows (``frames`` of them)."""

    model: Any
    """The ``mujoco.MjModel`` (its offscreen buffer at least the picture's size)."""
    size: tuple[int, int]
    qpos: np.ndarray
    """``(frames, nq)``."""
    camera: str
    """``free`` (then ``lookat`` and the fixed distance and angles below) or a model camera's name."""
    lookat: np.ndarray | None
    """``(frames, 3)``: where the free camera looks at each frame."""
    distance: float
    azimuth: float
    elevation: float
    values: list[tuple[str, ...]] | None
    """The overlay's values at each frame (:attr:`mhbp.view.overlay.OverlayState.values`), or None for no overlay."""
    font_scale: int
    quality: str
    """``fast`` or ``high`` (:data:`mhbp.body.render.QUALITIES`)."""

    @property
    def frames(self) -> int:
        return len(self.qpos)

    def part(self, first: int, step: int) -> FramePlan:
        """The plan of frames ``first, first + step, …`` only (what one worker draws)."""
        pick = slice(first, None, step)
        return FramePlan(self.model, self.size, self.qpos[pick], self.camera,
                         None if self.lookat is None else self.lookat[pick], self.distance, self.azimuth,
                         self.elevation, None if self.values is None else self.values[pick], self.font_scale, self.quality)


def default_workers() -> int:
    """One rendering process per core this process may run on (at most :data:`MAX_WORKERS`)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_WORKERS))


def check_workers(workers: int) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 64:
        raise ViewError(f"--workers {workers!r} must be a whole number from 1 to 64",
                        hint=f"e.g. --workers {default_workers()} (one per core)")
    return workers


class FrameDrawer:
    """Draws the frames of a plan with one renderer (in a worker process)."""

    def __init__(self, plan: FramePlan) -> None:
        # deferred: MuJoCo and OpenGL only in the process that draws
        import mujoco

        # deferred: MuJoCo and OpenGL only in the process that draws
        from mhbp.body.render import OffscreenRenderer
        from mhbp.view.overlay import LABELS, text_width, wrap_rows

        self.plan, self._mujoco, self._wrap_rows, self._labels = plan, mujoco, wrap_rows, LABELS
        width, height = plan.size
        self.renderer = OffscreenRenderer(plan.model, width, height, font_scale=plan.font_scale, quality=plan.quality)
        self.data = mujoco.MjData(plan.model)
        self.text_width = text_width(self.renderer.char_widths)
        label_px = max(self.text_width(label) for label in LABELS)
        gap = 2 * self.text_width("M")
        self.value_px = max(int(OVERLAY_WIDTH * width) - label_px - gap,
                            min(width - label_px - gap, MIN_VALUE_CHARS * self.text_width("0")))
        """How wide (pixels) an overlay value's line may be: :data:`OVERLAY_WIDTH` of the picture,
        or more in a small one, up to its whole width."""
        if plan.camera == "free":
            self.camera: Any = mujoco.MjvCamera()
            self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
            self.camera.distance, self.camera.azimuth, self.camera.elevation = plan.distance, plan.azimuth, plan.elevation
        else:
            self.camera = plan.camera

    def draw(self, j: int, out: np.ndarray, costs: dict[str, float] | None = None) -> None:
        """Frame ``j`` of the plan into ``out`` (``(height, width, 3)`` uint8); ``costs`` as
        :meth:`mhbp.body.render.OffscreenRenderer.render` (with ``pose``: setting the body's pose)."""
        plan, mujoco = self.plan, self._mujoco
        start = time.process_time() if costs is not None else 0.0
        self.data.qpos[:] = plan.qpos[j]
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(plan.model, self.data)
        if plan.lookat is not None:
            self.camera.lookat[:] = plan.lookat[j]
        text = None if plan.values is None else self.overlay_text(plan.values[j])
        if costs is not None:
            costs["pose"] = costs.get("pose", 0.0) + time.process_time() - start
        self.renderer.render(self.data, self.camera, text, out=out, costs=costs)

    def overlay_text(self, values: tuple[str, ...]) -> tuple[str, str]:
        """The overlay's two columns for ``values``, each wrapped to :attr:`value_px` in the real font."""
        return self._wrap_rows(self._labels, values, self.value_px, self.text_width)

    def close(self) -> None:
        self.renderer.close()


@dataclass(frozen=True)
class _Job:
    plan: FramePlan
    """This worker's frames only."""
    first_slot: int
    """Where this worker's slots start in the shared buffer (sent with the job, as a descriptor)."""


def serve(fd: int) -> None:
    """A rendering process (:data:`WORKER_CODE`): take one job from the socket ``fd``, draw its
    frames into its slots, one message per frame."""
    # deferred: the connection's framing, only in a worker and its caller
    from multiprocessing.connection import Connection

    channel = socket.socket(fileno=fd)
    conn = Connection(os.dup(fd))
    drawer = None
    try:
        # deferred: imported before the job arrives, while the caller still re-simulates
        import mujoco  # noqa: F401

        import mhbp.body.render  # noqa: F401  # deferred: as MuJoCo, before the job

        _, fds, _, _ = socket.recv_fds(channel, 1, 1)  # the shared buffer (nothing when no job follows)
        job: _Job | None = conn.recv()
        if job is None:  # more workers were started than there are frames
            return
        width, height = job.plan.size
        frame_bytes = width * height * 3
        shared = mmap.mmap(fds[0], 0)
        os.close(fds[0])
        drawer = FrameDrawer(job.plan)
        conn.send(("ready",))
        credits = SLOTS
        for j in range(job.plan.frames):
            while credits == 0:
                if conn.recv() == ("free",):
                    credits += 1
            slot = j % SLOTS
            out = np.ndarray((height, width, 3), dtype=np.uint8, buffer=shared,
                             offset=(job.first_slot + slot) * frame_bytes)
            drawer.draw(j, out)
            conn.send(("frame", j, slot))
            credits -= 1
    except (EOFError, BrokenPipeError, ConnectionResetError):  # the caller is gone
        pass
    except BaseException as exc:  # noqa: BLE001 - reported to the caller, who raises it
        with contextlib.suppress(OSError):
            conn.send(("error", type(exc).__name__, getattr(exc, "message", str(exc)), getattr(exc, "hint", None)))
    finally:
        if drawer is not None:
            drawer.close()
        conn.close()
        channel.close()


def _raise_from(kind: str, message: str, hint: str | None) -> None:
    cls = getattr(errors, kind, None)
    if isinstance(cls, type) and issubclass(cls, MhbpError):
        raise cls(message, hint=hint)
    raise ViewError(f"a rendering process failed: {kind}: {message}")


def _receive(conn: Any, proc: subprocess.Popen) -> tuple:
    try:
        message = conn.recv()
    except (EOFError, OSError):
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(5)
        raise ViewError(f"a rendering process ended unexpectedly (exit code {proc.returncode})",
                        hint="run again with --workers 1 to see whether one process works") from None
    if message[0] == "error":
        _raise_from(*message[1:])
    return message


def _reserved_memory(size: int) -> int:
    """A descriptor of ``size`` bytes of memory no name points to (nothing is left behind whatever
    ends the process), with its space reserved (a full one would otherwise kill the process writing
    into its mapping): a memfd, else an unnamed file in the temporary folder."""
    problem: OSError | None = None
    makers = [lambda: os.memfd_create("mhbp-frames")] if hasattr(os, "memfd_create") else []
    makers.append(lambda: os.dup(tempfile.TemporaryFile().fileno()))
    for make in makers:
        fd = make()
        try:
            os.posix_fallocate(fd, 0, size)
            return fd
        except OSError as exc:
            problem = exc
            os.close(fd)
    raise ViewError(f"no room for {size / 1e6:.0f} MB of frames in memory or in {tempfile.gettempdir()}: {problem}",
                    hint="free some space, or choose a smaller --size or fewer --workers")


@contextlib.contextmanager
def _shared_buffer(size: int) -> Iterator[tuple[int, mmap.mmap]]:
    """:func:`_reserved_memory` of ``size`` bytes and its mapping, both closed at the end."""
    fd = _reserved_memory(size)
    try:
        shared = mmap.mmap(fd, size)
        try:
            yield fd, shared
        finally:
            with contextlib.suppress(BufferError):  # a caller still holds a frame: unmapped when it lets go
                shared.close()
    finally:
        os.close(fd)


class RenderPool:
    """``workers`` rendering processes, started (importing MuJoCo) before their frames are known,
    e.g. while the run is still being re-simulated; :meth:`frames` draws one plan with them."""

    def __init__(self, workers: int) -> None:
        # deferred: the connection's framing, only in a worker and its caller
        from multiprocessing.connection import Connection

        self.workers = check_workers(workers)
        env = dict(os.environ)
        env.setdefault("LP_NUM_THREADS", str(max(1, default_workers() // self.workers)))
        here = str(Path(mhbp.__file__).resolve().parent.parent)
        self._conns: list[Any] = []
        self._sockets: list[socket.socket] = []
        self._procs: list[subprocess.Popen] = []
        self._used = False
        try:
            for _ in range(self.workers):
                mine, theirs = socket.socketpair()
                try:
                    proc = subprocess.Popen([sys.executable, "-c", WORKER_CODE, str(theirs.fileno()), here],
                                            pass_fds=(theirs.fileno(),), env=env, stdin=subprocess.DEVNULL,
                                            start_new_session=True)
                finally:
                    theirs.close()
                self._sockets.append(mine)
                self._conns.append(Connection(os.dup(mine.fileno())))
                self._procs.append(proc)
        except BaseException:
            self.close()
            raise

    def frames(self, plan: FramePlan) -> Iterator[tuple[int, np.ndarray]]:
        """``(k, rgb)`` for every frame of ``plan`` in order; ``rgb`` is valid until the next frame
        is asked for. Once per pool; use it with :func:`contextlib.closing` so the workers stop as
        soon as the caller does (an error, Ctrl-C)."""
        if self._used:
            raise RuntimeError("a RenderPool draws one plan")
        self._used = True
        n = max(1, min(self.workers, plan.frames))
        width, height = plan.size
        frame_bytes = width * height * 3
        conns, procs = self._conns[:n], self._procs[:n]
        done = False
        with _shared_buffer(n * SLOTS * frame_bytes) as (fd, shared):
            try:
                for i, (sock, conn) in enumerate(zip(self._sockets, self._conns)):
                    socket.send_fds(sock, [b"b"], [fd] if i < n else [])
                    conn.send(_Job(plan.part(i, n), i * SLOTS) if i < n else None)
                for conn, proc in zip(conns, procs):
                    _receive(conn, proc)  # ("ready",): the worker has mapped the buffer and made its GL context
                for k in range(plan.frames):
                    w = k % n
                    _, j, slot = _receive(conns[w], procs[w])
                    assert j == k // n, (k, j)
                    offset = (w * SLOTS + slot) * frame_bytes
                    yield k, np.ndarray((height, width, 3), dtype=np.uint8, buffer=shared, offset=offset)
                    with contextlib.suppress(OSError):
                        conns[w].send(("free",))
                done = True
            finally:
                self.close(wait=done)

    def close(self, *, wait: bool = False) -> None:
        """End the workers: let them finish closing their GL context (``wait``), else kill them."""
        for conn in self._conns:
            conn.close()
        for sock in self._sockets:
            sock.close()
        for proc in self._procs:
            if wait:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(10)  # it has sent its last frame and is closing its GL context
            if proc.poll() is None:
                proc.kill()
            proc.wait()
        self._conns, self._sockets, self._procs = [], [], []

    def __enter__(self) -> RenderPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def render_frames(plan: FramePlan, workers: int) -> Iterator[tuple[int, np.ndarray]]:
    """:meth:`RenderPool.frames` of a pool of ``workers`` (at most one per frame) started for ``plan``."""
    with RenderPool(max(1, min(check_workers(workers), plan.frames))) as pool:
        yield from pool.frames(plan)
