"""``mhbp record``: one run of the agent, written to an MCAP log while the graph is built live.

Order of work: resolve the config (experiment name or TOML path, then the command-line
overrides), load the body, build the header (a run id derived from experiment, seed, config and
body, so the same inputs give the same bytes), drop any graph already stored under that run id,
then run the agent loop with the log writer and the live graph projector.

The log is written to ``LOG.partial`` and renamed to ``LOG`` only when the run ended cleanly
(completed, or interrupted with Ctrl-C); a crash leaves the readable ``.partial`` and never
touches an existing ``LOG``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import signal
import threading
import time
from collections.abc import Callable, Iterable
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mhbp.run.agent import Agent, AgentStats
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, LogError
from recorders.events import Event, RunEnded, RunStarted

TUTOR_KINDS = ("scripted", "human", "none")


# ---------------------------------------------------------------------- config and header


def resolve_config(
    target: str,
    *,
    sim_seconds: float | None = None,
    tutor: str | None = None,
    body: str | None = None,
) -> RunConfig:
    """The run config of ``target`` (experiment name or TOML path) with the command-line overrides."""
    from mhbp.config.experiments import load_config

    config = load_config(target)
    return override(config, sim_seconds=sim_seconds, tutor=tutor, body=body)


def override(config: RunConfig, *, sim_seconds: float | None = None, tutor: str | None = None, body: str | None = None) -> RunConfig:
    """``config`` with ``run.sim_seconds``, ``tutor.kind`` and ``body.path`` replaced when given."""
    if sim_seconds is not None:
        if isinstance(sim_seconds, bool) or not isinstance(sim_seconds, (int, float)) or not (
            math.isfinite(sim_seconds) and sim_seconds > 0
        ):
            raise ConfigError(f"--sim-seconds {sim_seconds!r} must be a positive number of simulated seconds")
        config = dataclasses.replace(config, run=dataclasses.replace(config.run, sim_seconds=float(sim_seconds)))
    if tutor is not None:
        if tutor not in TUTOR_KINDS:
            from mhbp.errors import did_you_mean

            raise ConfigError(f"--tutor {tutor!r} is not a tutor kind{did_you_mean(tutor, TUTOR_KINDS)}; use one of {', '.join(TUTOR_KINDS)}")
        config = dataclasses.replace(config, tutor=dataclasses.replace(config.tutor, kind=tutor))
    if body is not None:
        config = dataclasses.replace(config, body=dataclasses.replace(config.body, path=str(body)))
    if config.tutor.kind not in TUTOR_KINDS:
        raise ConfigError(f"tutor.kind = {config.tutor.kind!r} is not one of {', '.join(TUTOR_KINDS)}")
    return config


def run_id_for(config: RunConfig, seed: int, body_sha256: str) -> str:
    """``<experiment>-s<seed>-<10 hex>``: a hash of the resolved config and the body, so equal inputs share it."""
    blob = json.dumps({"config": config.to_dict(), "seed": seed, "body": body_sha256}, sort_keys=True, separators=(",", ":"))
    digest = hashlib.sha256(blob.encode()).hexdigest()[:10]
    return f"{config.experiment}-s{seed}-{digest}"


def make_header(config: RunConfig, seed: int, body: Any, run_id: str | None = None) -> RunStarted:
    """The run header (event 0) for ``config``, ``seed`` and a loaded body (``run_id`` overrides the derived id)."""
    from recorders.versions import current_versions

    return RunStarted(
        t_ns=0,
        run_id=run_id if run_id is not None else run_id_for(config, seed, body.sha256),
        experiment=config.experiment,
        seed=seed,
        config=config.to_dict(),
        body_name=body.name,
        body_sha256=body.sha256,
        versions=current_versions(),
    )


_RUN_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,127}$")


def check_run_id(run_id: str) -> None:
    """A run id is 1–128 letters, digits, ``.``, ``_`` or ``-`` (it names files and graph keys)."""
    if not isinstance(run_id, str) or not _RUN_ID.match(run_id):
        raise ConfigError(f"run id {run_id!r} is not usable", hint="use letters, digits, '.', '_' or '-', e.g. my-run-1")


def partial_path(out: Path) -> Path:
    """Where the log is written until the run ends cleanly."""
    return out.with_name(out.name + ".partial")


def default_output(header: RunStarted) -> Path:
    return Path.cwd() / f"{header.run_id}.mcap"


# ---------------------------------------------------------------------- the recording


@dataclass
class RecordResult:
    path: Path
    """The finished log (or the ``.partial`` left by a crash)."""
    header: RunStarted
    stats: AgentStats
    wall_seconds: float
    flush_seconds: float
    """Wall time spent in graph projector flushes (Neo4j writes)."""
    completed: bool

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return (self.stats.sim_ns / 1e9) / self.wall_seconds if self.wall_seconds > 0 else math.inf


class _TimedProjector:
    """Wraps the live projector to measure time spent flushing (and count flushes)."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.seconds = 0.0
        self.flushes = 0

    def process_event(self, index: int, event: Event) -> None:
        start = time.perf_counter()
        self.inner.process_event(index, event)  # may flush when its batch fills
        self.seconds += time.perf_counter() - start

    def flush(self) -> None:
        start = time.perf_counter()
        self.inner.flush()
        self.seconds += time.perf_counter() - start
        self.flushes += 1


def record(
    config: RunConfig,
    seed: int = 0,
    *,
    out: Path | None = None,
    realtime: bool = False,
    driver: Any = None,
    database: str | None = None,
    on_step: Callable[[AgentStats], None] | None = None,
    on_start: Callable[[RunStarted, Path], None] | None = None,
    stop: Callable[[], bool] | None = None,
    tutor_announce: Path | None = None,
    handle_sigint: bool = True,
    run_id: str | None = None,
    inputs: Any = None,
) -> RecordResult:
    """Record one run; see the module docstring. ``driver``/``database`` default to ``resolve_settings()``.

    ``run_id`` replaces the derived run id (two recordings with the same id and inputs give the same
    bytes). ``inputs`` replaces the human tutor's socket with another :class:`~mhbp.tutor.InputSource`
    (e.g. :class:`~mhbp.tutor.LogInputSource` to re-apply a log's tutor input)."""
    from mhbp.body import load_body
    from mhbp.body.controller import Controller
    from mhbp.graphdb.read import GraphReader
    from mhbp.ids import IdCounter
    from projections.graph import GraphProjector
    from recorders.writer import LogWriter

    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"--seed {seed!r} must be a non-negative whole number")
    if run_id is not None:
        check_run_id(run_id)
    body = load_body(config.body.path)
    header = make_header(config, seed, body, run_id)
    out = Path(out) if out is not None else default_output(header)
    if out.is_dir():
        raise LogError(f"output {out} is a directory", hint="give a file name, e.g. -o run.mcap")
    if not out.parent.is_dir():
        raise LogError(f"output folder {out.parent} does not exist", hint="create it or choose another -o")
    partial = partial_path(out)

    from mhbp.graphdb.connect import driver_or_open

    driver, database, own_driver = driver_or_open(driver, database)
    try:
        controller = Controller(body, config)
        projector = _TimedProjector(GraphProjector(driver, database=database))
        projector.inner.drop(header.run_id)  # re-recording the same run starts from an empty graph
        graph = GraphReader(driver, database, header.run_id)
        tutor_ctx: Any = nullcontext(None)
        if config.tutor.kind == "human" and inputs is None:
            from mhbp.run.tutor import TutorServer

            tutor_ctx = TutorServer(header.run_id, announce=tutor_announce)
        with _interrupt_flag(handle_sigint) as interrupted, tutor_ctx as server:
            stopper = _any_of(interrupted, stop)
            sink = _LateSink()
            pacer = _Pacer() if realtime else None
            # Building the agent builds the engines: a config or body they refuse (unknown motor, a
            # scripted task without its sites …) stops here, before any file exists.
            agent = Agent(
                config=config, seed=seed, header=header, controller=controller, writer=sink,
                projector=projector, graph=graph, ids=IdCounter(), inputs=inputs if inputs is not None else server,
                stop=stopper, pace=pacer, on_step=on_step,
            )
            writer = sink.inner = LogWriter(partial, header, flush_seconds=config.run.flush_seconds)
            if on_start is not None:
                on_start(header, partial)
            wall0 = time.perf_counter()
            if pacer is not None:
                pacer.wall0 = wall0
            try:
                stats = agent.run()
            except BaseException as exc:
                reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"error: {type(exc).__name__}: {exc}"
                _close(writer, projector, agent, RunEnded(t_ns=controller.time_ns, reason=reason[:500]))
                if isinstance(exc, KeyboardInterrupt):
                    os.replace(partial, out)
                raise
            _close(writer, projector, agent, agent.ended_event())
            wall = time.perf_counter() - wall0
        os.replace(partial, out)
        return RecordResult(out, header, stats, wall, projector.seconds, completed=stats.ended == "completed")
    finally:
        if own_driver:
            driver.close()


def _close(writer: Any, projector: Any, agent: Agent, ended: RunEnded) -> None:
    """Append ``RunEnded`` to the log and the live graph, finish the file."""
    try:
        index = writer.count
        writer.close(ended)
        agent.stats.events += 1
        projector.process_event(index, ended)
        projector.flush()
    finally:
        writer.close()


class _Pacer:
    """Sleeps so that simulated time does not run ahead of the wall clock (``--realtime``)."""

    def __init__(self) -> None:
        self.wall0 = time.perf_counter()

    def __call__(self, now_ns: int) -> None:
        ahead = self.wall0 + now_ns / 1e9 - time.perf_counter()
        if ahead > 0:
            time.sleep(ahead)


class _LateSink:
    """The agent's writer, bound to the log file once the engines have accepted the config."""

    inner: Any = None

    def write(self, event: Event) -> int:
        return self.inner.write(event)

    def advance(self, t_ns: int) -> None:
        self.inner.advance(t_ns)


def _any_of(*checks: Callable[[], bool] | None) -> Callable[[], bool]:
    live = [c for c in checks if c is not None]
    return lambda: any(c() for c in live)


@contextmanager
def _interrupt_flag(enabled: bool):
    """First Ctrl-C asks the loop to stop at the next micro-action boundary; a second one raises."""
    flag = threading.Event()
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield flag.is_set
        return

    def handler(signum: int, frame: Any) -> None:
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag.is_set
    finally:
        signal.signal(signal.SIGINT, previous)


# ---------------------------------------------------------------------- projecting a log elsewhere


def project_events_as(driver: Any, database: str, events: Iterable[Event], run_id: str) -> int:
    """Project ``events`` (a whole log, header first) into the graph under another ``run_id``.

    Only the header carries the run id, so renaming it projects the same log into a fresh
    namespace (used to compare the live graph with an offline projection side by side).
    Returns the number of events fed."""
    from projections.graph import GraphProjector

    projector = GraphProjector(driver, database=database)
    projector.drop(run_id)
    count = 0
    for index, event in enumerate(events):
        if index == 0:
            if not isinstance(event, RunStarted):
                raise LogError(f"event 0 is {event.KIND}, not the run header")
            event = dataclasses.replace(event, run_id=run_id)
        projector.process_event(index, event)
        count += 1
    projector.flush()
    return count
