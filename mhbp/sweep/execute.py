"""Running sweep tasks on Ray: a quiet local instance by default, or an existing cluster by address.

The local instance is bound to 127.0.0.1, has no dashboard, keeps worker output out of the
client's terminal, uses token authentication and a small object store (logs are small), and is
shut down when the sweep ends. At most as many tasks are in flight as the cluster has CPUs, so
"running" in the progress bar is what runs, and Ctrl-C has only those to cancel.
"""

from __future__ import annotations

import logging
import os
import secrets
import shutil
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mhbp
from mhbp.errors import MhbpError
from mhbp.sweep.worker import TaskOutcome, TaskSpec, run_task

OBJECT_STORE_BYTES = 200 * 1024 * 1024
"""Object store of the local instance: logs come back through it, and they are small."""


class SweepError(MhbpError):
    """A sweep could not run as asked (Ray unreachable, an output folder in the way …)."""


@dataclass
class RayInfo:
    """What the sweep runs on."""

    address: str
    """``local`` or the cluster address that was joined."""
    cpus: int
    """CPUs Ray offers for tasks: the most tasks in flight at once."""
    start_seconds: float
    """Wall time of ``ray.init`` (Ray's start-up, measured)."""


def _package_root() -> str:
    return str(Path(mhbp.__file__).resolve().parent.parent)


def _local_environment() -> dict[str, str]:
    """Settings for a local instance; its processes (and so the workers) inherit them.

    Loopback only (Ray otherwise advertises the machine's address), explicit token
    authentication (no warning; the token is kept user-only in ~/.ray), no usage statistics, and
    ``PYTHONPATH`` leading to this very ``mhbp`` so the workers import the same code."""
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    root = _package_root()
    return {
        "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0",
        "RAY_AUTH_MODE": os.environ.get("RAY_AUTH_MODE", "token"),
        "RAY_USAGE_STATS_ENABLED": os.environ.get("RAY_USAGE_STATS_ENABLED", "0"),
        "PYTHONPATH": os.pathsep.join(paths if root in paths else [root, *paths]),
    }


@contextmanager
def _environment(values: dict[str, str]) -> Iterator[None]:
    """``os.environ`` with ``values`` inside the block, restored after it."""
    before = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for key, value in before.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


MAX_TEMP_BASE = 30
"""The longest temporary folder a Ray session goes under: Ray adds about 75 bytes to reach its sockets."""

TOKEN_PATH = Path("~/.ray/auth_token")
"""Where Ray reads the token of its token authentication (and would write one, readable by all)."""


def private_token(path: Path = TOKEN_PATH) -> Path:
    """The local instance's token, user-only: made here (256 random bits, as Ray makes them) when
    missing, so Ray never writes it with the umask's permissions; an existing token file and its
    folder are made user-only (``chmod 600`` and ``700``)."""
    path = path.expanduser()
    path.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(path.parent, 0o700)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        os.chmod(path, 0o600)
        return path
    with os.fdopen(fd, "w") as f:
        f.write(secrets.token_hex(32))
    return path


@contextmanager
def private_temp_dir() -> Iterator[str]:
    """A user-only folder for the local instance's session files (Ray's own default, /tmp/ray, is
    world-writable and keeps every session), removed when the instance has shut down. It is made
    in the temporary folder, or in /tmp when that path is too long for the sockets Ray puts under
    it (a Unix socket's path has at most 107 bytes)."""
    base = tempfile.gettempdir()
    folder = tempfile.mkdtemp(prefix="mhbp-ray-", dir=base if len(base) <= MAX_TEMP_BASE else "/tmp")
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@contextmanager
def ray_session(workers: int, address: str | None = None) -> Iterator[RayInfo]:
    """Start (or join) Ray for the ``with`` block and shut it down after."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise SweepError(f"--workers {workers!r} must be a whole number >= 1")
    address = address or os.environ.get("RAY_ADDRESS") or None
    with ExitStack() as stack:
        temp_dir = stack.enter_context(private_temp_dir()) if address is None else None
        yield stack.enter_context(_ray(workers, address, temp_dir))


@contextmanager
def _ray(workers: int, address: str | None, temp_dir: str | None) -> Iterator[RayInfo]:
    start = time.perf_counter()
    try:
        if address is None:
            if os.environ.get("RAY_AUTH_MODE", "token") == "token":
                private_token()
            with _environment(_local_environment()):
                # deferred: Ray is heavy and reads its environment when imported: only a running sweep loads it
                import ray

                if ray.is_initialized():
                    raise SweepError("Ray is already initialised in this process", hint="run one sweep at a time per process")
                ray.init(
                    address="local", num_cpus=workers, include_dashboard=False, log_to_driver=False,
                    _node_ip_address="127.0.0.1", object_store_memory=OBJECT_STORE_BYTES,
                    logging_level=logging.ERROR, namespace="mhbp-sweep", _temp_dir=temp_dir,
                )
        else:
            with _environment({"RAY_USAGE_STATS_ENABLED": os.environ.get("RAY_USAGE_STATS_ENABLED", "0")}):
                # deferred: Ray is heavy and reads its environment when imported: only a running sweep loads it
                import ray

                ray.init(address=address, log_to_driver=False, logging_level=logging.ERROR, namespace="mhbp-sweep")
    except MhbpError:
        raise
    except Exception as exc:  # noqa: BLE001 - Ray raises many kinds; the user needs one line
        where = "a local Ray instance" if address is None else f"the Ray cluster at {address}"
        raise SweepError(
            f"could not start {where}: {' '.join(str(exc).split())[:300]}",
            hint="check 'ray status --address ADDR' on the cluster" if address else "is /tmp writable and is there free memory?",
        ) from None
    elapsed = time.perf_counter() - start
    try:
        cpus = int(ray.cluster_resources().get("CPU", 0)) if address is not None else workers
        if cpus < 1:
            raise SweepError(f"the Ray cluster at {address} offers no CPU for tasks")
        yield RayInfo(address=address or "local", cpus=cpus, start_seconds=elapsed)
    finally:
        ray.shutdown()


class TaskRunner:
    """Submits task specs to Ray (at most ``slots`` in flight) and hands back their outcomes."""

    def __init__(self, slots: int) -> None:
        # deferred: Ray is heavy and reads its environment when imported: only a running sweep loads it
        import ray

        self._ray = ray
        self._remote = ray.remote(num_cpus=1, max_retries=0)(run_task)
        self.slots = slots
        self.in_flight: dict[Any, TaskSpec] = {}

    def submit(self, spec: TaskSpec) -> None:
        self.in_flight[self._remote.remote(spec)] = spec

    def has_room(self) -> bool:
        return len(self.in_flight) < self.slots

    def wait(self, timeout: float) -> list[TaskOutcome]:
        """Outcomes of the tasks that finished within ``timeout`` seconds (maybe none)."""
        if not self.in_flight:
            return []
        done, _ = self._ray.wait(list(self.in_flight), num_returns=len(self.in_flight), timeout=timeout)
        return [self._collect(ref) for ref in done]

    def _collect(self, ref: Any) -> TaskOutcome:
        spec = self.in_flight.pop(ref)
        try:
            outcome = self._ray.get(ref)
        except self._ray.exceptions.TaskCancelledError:
            return TaskOutcome(index=spec.index, run_id=spec.run_id, status="interrupted", error="cancelled")
        except Exception as exc:  # noqa: BLE001 - a worker that died, a cluster that went away
            text = " ".join(str(exc).split())
            return TaskOutcome(index=spec.index, run_id=spec.run_id, status="failed", error=f"Ray: {type(exc).__name__}: {text[:300]}")
        return outcome

    def cancel_all(self, force: bool = False) -> None:
        """Ask every task in flight to stop (``KeyboardInterrupt`` in the worker; ``force`` kills it)."""
        for ref in list(self.in_flight):
            try:
                self._ray.cancel(ref, force=force)
            except Exception:  # noqa: BLE001 - already finished
                pass

    def drain(self, timeout: float) -> list[TaskOutcome]:
        """Outcomes of the tasks in flight, waiting up to ``timeout`` seconds; the rest count as interrupted."""
        outcomes: list[TaskOutcome] = []
        deadline = time.monotonic() + timeout
        while self.in_flight and time.monotonic() < deadline:
            outcomes += self.wait(min(0.5, max(0.0, deadline - time.monotonic())))
        for ref, spec in list(self.in_flight.items()):
            self.in_flight.pop(ref)
            outcomes.append(TaskOutcome(index=spec.index, run_id=spec.run_id, status="interrupted", error="did not stop in time"))
        return outcomes


@contextmanager
def in_process_session() -> Iterator[RayInfo]:
    """What :func:`ray_session` gives, for tasks run one at a time in this process (no Ray)."""
    yield RayInfo(address="in-process", cpus=1, start_seconds=0.0)


class InProcessRunner:
    """:class:`TaskRunner`'s interface over this process: one task at a time, run by :meth:`wait`.

    The task's own SIGINT flag (:func:`run_task`) takes the first Ctrl-C and ends its recording
    cleanly; :attr:`stopped` then tells the driver to submit nothing more."""

    def __init__(self) -> None:
        self.slots = 1
        self.in_flight: dict[int, TaskSpec] = {}
        self.stopped = False

    def submit(self, spec: TaskSpec) -> None:
        self.in_flight[spec.index] = spec

    def has_room(self) -> bool:
        return not self.in_flight

    def wait(self, timeout: float) -> list[TaskOutcome]:
        """Run the submitted task to its end (``timeout`` does not apply: nothing else runs meanwhile)."""
        outcomes = [run_task(spec) for spec in self.in_flight.values()]
        self.in_flight.clear()
        self.stopped = self.stopped or any(o.status == "interrupted" for o in outcomes)
        return outcomes

    def cancel_all(self, force: bool = False) -> None:
        """Nothing runs between two calls of :meth:`wait`: nothing to cancel."""

    def drain(self, timeout: float) -> list[TaskOutcome]:
        outcomes = [TaskOutcome(index=s.index, run_id=s.run_id, status="interrupted", error="not started")
                    for s in self.in_flight.values()]
        self.in_flight.clear()
        return outcomes


def run_in_process(specs: Sequence[TaskSpec]) -> list[TaskOutcome]:
    """The same tasks one after another in this process, without Ray (the benchmark's baseline)."""
    return [run_task(spec) for spec in specs]
