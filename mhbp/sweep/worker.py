"""One sweep task, as a Ray worker runs it: record into a private temporary folder, return the bytes.

The worker needs no filesystem shared with the client: the log comes back as the task's return
value and the client writes it. The recording is exactly ``mhbp record`` of the task's config and
seed (same function; with ``--graph live|after`` the same settings resolution for Neo4j: ``NEO4J_*``
or the local server's state file of the machine the worker runs on; with ``--graph none`` no Neo4j
at all), so its bytes equal a single run's.
"""

from __future__ import annotations

import hashlib
import os
import socket
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mhbp.errors import MhbpError
from mhbp.sweep.interrupt import sigint_flag


@dataclass(frozen=True)
class TaskSpec:
    """What a worker gets: plain data only (no code is sent with it)."""

    index: int
    run_id: str
    seed: int
    config: dict[str, Any]
    """``RunConfig.to_dict()`` of the task."""
    versions: dict[str, str]
    """The client's byte-relevant versions; a worker with others refuses (its log would differ)."""
    graph: str = "live"
    """When the task's Neo4j graph is built (``mhbp record --graph``): ``live``, ``after`` or ``none``;
    the log is the same whichever."""


@dataclass
class TaskOutcome:
    """What a worker sends back."""

    index: int
    run_id: str
    status: str
    """``done`` (a complete log), ``failed`` or ``interrupted``."""
    log: bytes | None = None
    """The complete log (``done``), or what was written before the failure (may be None)."""
    sha256: str = ""
    wall_seconds: float = 0.0
    sim_seconds: float = 0.0
    error: str = ""
    host: str = field(default_factory=socket.gethostname)
    pid: int = field(default_factory=os.getpid)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return text if isinstance(exc, MhbpError) else f"{type(exc).__name__}: {text}"


def run_task(spec: TaskSpec, scratch: str | None = None) -> TaskOutcome:
    """Record ``spec`` and return its log; an error becomes a ``failed`` outcome, never an exception."""
    # deferred: runs in a Ray worker: the recorder and MuJoCo load there, not in the driver
    from mhbp.config.schema import config_from_dict
    from mhbp.run.options import partial_path
    from mhbp.run.record import record
    from recorders.versions import current_versions

    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mhbp-sweep-", dir=scratch) as folder:
        out = Path(folder) / f"{spec.run_id}.mcap"

        def outcome(status: str, error: str = "", sim: float = 0.0) -> TaskOutcome:
            path = out if out.exists() else partial_path(out)
            data = path.read_bytes() if path.exists() else None
            return TaskOutcome(
                index=spec.index, run_id=spec.run_id, status=status, log=data,
                sha256=hashlib.sha256(data).hexdigest() if data is not None else "",
                wall_seconds=time.perf_counter() - start, sim_seconds=sim, error=error,
            )

        # ray.cancel() sends SIGINT: a flag the recording polls at each micro-action, so a cancel never
        # lands as a KeyboardInterrupt inside the Neo4j driver or the log writer
        with sigint_flag() as cancelled:
            try:
                mine = current_versions()
                if mine != spec.versions:
                    differ = sorted(k for k in set(mine) | set(spec.versions) if mine.get(k) != spec.versions.get(k))
                    detail = ", ".join(f"{k} {mine.get(k, 'missing')} here, {spec.versions.get(k, 'missing')} on the client" for k in differ)
                    return outcome("failed", f"worker {socket.gethostname()} has other versions ({detail}); install the client's pinned versions (constraints.txt)")
                config = config_from_dict(spec.config, where=f"task {spec.run_id}: config")
                if cancelled():
                    return outcome("interrupted", "cancelled before it started")
                result = record(config, spec.seed, out=out, handle_sigint=False, stop=cancelled, graph=spec.graph)
            except KeyboardInterrupt:  # a second cancel, or one outside the main thread
                return outcome("interrupted", "interrupted")
            except Exception as exc:  # noqa: BLE001 - every error is one line in the sweep's report
                return outcome("failed", _one_line(exc))
        if result.header.run_id != spec.run_id:
            return outcome("failed", f"the worker derived run id {result.header.run_id}, the client {spec.run_id} (another body file?)")
        if not result.completed:
            return outcome("interrupted", f"the run ended early: {result.stats.ended}", result.stats.sim_ns / 1e9)
        return outcome("done", sim=result.stats.sim_ns / 1e9)
