"""``mhbp record``: one run of the agent, written to an MCAP log while the graph is built live.

Order of work: check the options (:mod:`mhbp.run.options`), load the body, build the header
(:mod:`mhbp.run.header`: a run id derived from experiment, seed, config and body, so the same
inputs give the same bytes), then wire the run (:class:`~mhbp.run.session.Session`, which drops
any graph stored under that run id and builds the engines) and run it with the log writer.
What recording adds to the session: the log file, a lease on the run id in the graph (a second
recording of the same run id is refused, see :mod:`mhbp.run.lease`), the human tutor's socket,
Ctrl-C/SIGTERM handling and ``--realtime`` pacing.

The graph (``graph=``, ``mhbp record --graph``): ``live`` (default) projects the events in a
background thread as soon as the log has them on disk (:class:`projections.live.LiveGraph`: the
graph follows the log, never leads it); ``after`` projects the finished log once the run ends;
``none`` leaves it to ``mhbp project``. A live graph that fails (Neo4j gone) stops the recording at
the next event with one line naming the kept log, which holds every event and which the graph never
got ahead of (``mhbp project LOG`` completes the graph from it); one that fails while the run is
closed is reported after the log is finished and renamed.

The log is written to ``LOG.partial`` and renamed to ``LOG`` only when the run ended cleanly
(completed, or interrupted with Ctrl-C or SIGTERM); a crash leaves the readable ``.partial`` and never
touches an existing ``LOG``.
"""

from __future__ import annotations

import errno
import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import neo4j

from mhbp.body import load_body
from mhbp.config.engine_tables import complete as complete_engine_settings
from mhbp.config.model import RunConfig
from mhbp.errors import GraphError, LogError, MhbpError, Neo4jUnavailableError
from mhbp.graphdb.connect import driver_or_open
from mhbp.run.header import make_header
from mhbp.run.lease import RunLease
from mhbp.run.options import check_graph_mode, check_output, check_run_id, check_seed, partial_path, resolve_config
from mhbp.run.pacing import Pacer
from mhbp.run.session import Memory, MemoryFactory, Session, graph_memory, live_graph_memory, no_graph_memory
from mhbp.run.stats import AgentStats
from mhbp.run.tutor import TutorServer
from projections.graph import GraphProjector
from projections.project import project_log
from recorders.events import Event, RunEnded, RunStarted
from recorders.writer import LogWriter

__all__ = ["RecordResult", "partial_path", "record", "resolve_config"]


@dataclass
class RecordResult:
    path: Path
    """The finished log (or the ``.partial`` left by a crash)."""
    header: RunStarted
    stats: AgentStats
    wall_seconds: float
    flush_seconds: float
    """Wall time the recording waited for the graph (a full queue, syncs before engine reads)."""
    completed: bool
    graph: str = "live"
    """``live``, ``after`` or ``none``: how the graph was (or was not) built."""
    graph_seconds: float = 0.0
    """Wall time of the projection after the run (``graph="after"``)."""

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return (self.stats.sim_ns / 1e9) / self.wall_seconds if self.wall_seconds > 0 else math.inf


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
    observers: Iterable[object] = (),
    memory: MemoryFactory = graph_memory,
    graph: str = "live",
) -> RecordResult:
    """Record one run; see the module docstring. ``driver``/``database`` default to ``resolve_settings()``.

    ``run_id`` replaces the derived run id (two recordings with the same id and inputs give the same
    bytes). ``inputs`` replaces the human tutor's socket with another :class:`~mhbp.run.inputs.InputSource`
    (e.g. :class:`~mhbp.run.inputs.LogInputSource` to re-apply a log's tutor input). ``observers``
    watch the run and ``memory`` builds what it remembers into (see :mod:`mhbp.run.session`); with
    the default :func:`~mhbp.run.session.graph_memory`, ``graph`` says when the Neo4j graph is
    built: ``live``, ``after`` or ``none`` (module doc)."""
    check_seed(seed)
    if run_id is not None:
        check_run_id(run_id)
    check_graph_mode(config, graph)
    config = complete_engine_settings(config)  # the header carries every extra engine's settings
    body = load_body(config.body.path)
    header = make_header(config, seed, body, run_id)
    out = check_output(Path(out) if out is not None else Path.cwd() / f"{header.run_id}.mcap")
    partial = partial_path(out)

    driver, database, own_driver = driver_or_open(driver, database)
    lease = RunLease(driver, database, header.run_id)  # the run writes the graph of its run id
    try:
        lease.acquire()  # before the run's graph is dropped: a second recording of the run id stops here
        if memory is not graph_memory:
            remembered = memory(driver, database, header.run_id, key=None)
        elif graph == "live":
            remembered = live_graph_memory(driver, database, header.run_id)
        else:
            remembered = no_graph_memory(driver, database, header.run_id, graph)
        tutor_ctx: Any = nullcontext(None)
        if config.tutor.kind == "human" and inputs is None:
            tutor_ctx = TutorServer(header.run_id, announce=tutor_announce)
        with _interrupt_flag(handle_sigint) as interrupted, tutor_ctx as server:
            sink = _LateSink()
            pacer = Pacer() if realtime else None
            session = Session(
                config, seed, body, header, writer=sink, memory=remembered,
                inputs=inputs if inputs is not None else server, stop=_any_of(interrupted, stop),
                pace=pacer, on_step=on_step, observers=observers,
            )
            try:
                writer = sink.inner = LogWriter(partial, header, flush_seconds=config.run.flush_seconds)
            except OSError as exc:
                raise LogError(f"cannot start the log {partial}: {exc.strerror or exc}", hint="free some space or choose another -o") from None
            attach = getattr(remembered.projector, "attach", None)
            if attach is not None:
                attach(writer)  # the live graph applies only what this log has on disk
            if on_start is not None:
                on_start(header, partial)
            wall0 = time.perf_counter()
            if pacer is not None:
                pacer.wall0 = wall0
            try:
                stats = session.run()
            except BaseException as exc:
                failure = _io_failure(exc, partial, writer)
                if failure is None:
                    reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"error: {type(exc).__name__}: {exc}"
                    _close(writer, session, remembered, RunEnded(t_ns=session.time_ns, reason=reason[:500]))
                    if isinstance(exc, KeyboardInterrupt):
                        os.replace(partial, out)
                    raise
                _end_after(failure, writer, session, remembered, RunEnded(t_ns=session.time_ns, reason=f"error: {failure}"[:500]))
                raise failure from None
            try:
                graph_failure = _close(writer, session, remembered, session.ended_event())
            except BaseException as exc:
                failure = _io_failure(exc, partial, writer)
                if failure is None:
                    raise
                _end_after(failure, writer, session, remembered, None)
                raise failure from None
            wall = time.perf_counter() - wall0
        os.replace(partial, out)
        if graph_failure is not None:
            raise graph_failure  # the log is complete and has its name: one line, non-zero exit
        graph_seconds = 0.0
        if graph == "after":
            start = time.perf_counter()
            project_log(out, {"graph": GraphProjector(driver, database=database)})
            graph_seconds = time.perf_counter() - start
        return RecordResult(out, header, stats, wall, session.flush_seconds, completed=stats.ended == "completed",
                            graph=graph, graph_seconds=graph_seconds)
    finally:
        lease.release()
        if own_driver:
            driver.close()


def _close(writer: LogWriter, session: Session, memory: Memory, ended: RunEnded, *, graph: bool = True) -> GraphError | None:
    """Append ``RunEnded`` to the log and (unless ``graph`` is False) the graph, finish the file,
    stop the live graph.

    Returns the live graph's failure instead of raising it: the log is complete whatever it is,
    and the caller names it before reporting the failure (None with ``graph=False``)."""
    failure: GraphError | None = None
    try:
        index = writer.count
        writer.close(ended)
        if graph:
            try:
                session.end(index, ended)
            except GraphError as exc:
                failure = exc
        else:
            session.stats.events += 1
    finally:
        writer.close()
        close = getattr(memory.projector, "close", None)
        try:
            if close is not None:
                close()
        except GraphError as exc:
            failure = failure or exc
    return failure if graph else None


def _io_failure(exc: BaseException, partial: Path, writer: LogWriter) -> MhbpError | None:
    """The one-line error for a full disk or a lost Neo4j server during a recording, else None.

    Both name the partial log, which keeps every event written before the failure."""
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return LogError(
            f"the disk is full: the recording stopped at event {writer.count}; the partial log is kept as {partial}",
            hint=f"free some space, then 'mhbp log recover {partial} OUT' completes what it holds",
        )

    if isinstance(exc, GraphError):
        text, hint = exc.message, exc.hint
    elif isinstance(exc, (neo4j.exceptions.ServiceUnavailable, neo4j.exceptions.SessionExpired)):
        text, hint = f"lost the Neo4j server: {exc}", "start the server again (or fix NEO4J_URI)"
    else:
        return None
    one_line = " ".join(str(text).split())  # the driver's text spans lines
    return Neo4jUnavailableError(f"{one_line}; the recording stopped and its log is kept as {partial}", hint=hint)


def _end_after(failure: MhbpError, writer: LogWriter, session: Session, memory: Memory, ended: RunEnded | None) -> None:
    """Finish the log after ``failure``, never through the graph: on a full disk write nothing more
    (what is on disk stays readable), else append ``ended`` and the footer when the disk takes them.
    The live graph's thread is stopped either way (its own failure is part of ``failure``)."""
    try:
        if isinstance(failure, LogError) or ended is None:
            writer.abandon()
            return
        try:
            _close(writer, session, memory, ended, graph=False)
        except OSError:
            writer.abandon()
    finally:
        close = getattr(memory.projector, "close", None)
        if close is not None:
            try:
                close()
            except MhbpError:
                pass  # already reported as ``failure``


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


_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""Ctrl-C, and what ``kill``, ``timeout`` and ``docker stop`` send: both end a recording cleanly."""


@contextmanager
def _interrupt_flag(enabled: bool):
    """A first Ctrl-C or SIGTERM asks the loop to stop at the next micro-action boundary (the log
    gets its ``run_ended`` and footer); a second one raises."""
    flag = threading.Event()
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield flag.is_set
        return

    def handler(signum: int, frame: Any) -> None:
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()

    previous = {sig: signal.signal(sig, handler) for sig in _STOP_SIGNALS}
    try:
        yield flag.is_set
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
