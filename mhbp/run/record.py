"""``mhbp record``: one run of the agent, written to an MCAP log (and, when asked, into the Neo4j graph).

Order of work: check the options (:mod:`mhbp.run.options`), load the body, build the header
(:mod:`mhbp.run.header`: a run id derived from experiment, seed, config and body, so the same
inputs give the same bytes), claim the output (:mod:`mhbp.outputs`), then — only when the run
writes a graph — open Neo4j and take the run id's lease, then wire the run
(:class:`~mhbp.run.session.Session`, which builds the engines) and run it with the log writer.

Exclusion: the log file is the run's own claim — ``LOG.partial`` created exclusively and locked
for the whole run, so a second recording into the same ``-o`` is refused in one line, an existing
log is replaced only with ``force`` (``--force``), and a stale ``LOG.partial`` of a crashed
recording is refused (recover it with ``mhbp log recover``, delete it, or ``--force``). The Neo4j
lease on the run id (:mod:`mhbp.run.lease`) is taken only where two runs could write the same
graph: ``--graph live`` and ``--graph after``.

The graph (``graph=``, ``mhbp record --graph``) is a sink the run asks for
(:mod:`mhbp.run.graph_sink`): ``live`` (default) projects the events in a background thread as
soon as the log has them on disk (:class:`projections.live.LiveGraph`: the graph follows the log,
never leads it); ``after`` projects the finished log once the run ends; ``none`` opens no driver
and needs no server (a graph already stored under the run id is left alone; ``mhbp project``
builds one later). A live graph that fails (Neo4j gone) stops the recording at the next event with
one line naming the kept log, which holds every event and which the graph never got ahead of
(``mhbp project LOG`` completes the graph from it); one that fails while the run is closed is
reported after the log is finished and renamed.

The log is written to ``LOG.partial`` and renamed to ``LOG`` only when the run ended cleanly
(completed, or interrupted with Ctrl-C, SIGTERM or SIGHUP); a crash leaves the readable ``.partial`` and never
touches an existing ``LOG``.

:func:`open_recording` is the same recording held open for a driver that steps its session
(:mod:`mhbp.gym`: a Gymnasium environment's ``step`` calls; :meth:`Session.step`): the log is closed,
and renamed, when the ``with`` block ends (a loop still going is interrupted first). :func:`record`
is ``open_recording`` and the whole loop; a run whose extra engine is driven from outside
(``ActionChosen``) is driven by that engine's ``driver`` (the benchmark's ``ppo`` and ``dqn``: a
Stable-Baselines3 training run), refused when it has none (``gym``: only a Gymnasium user drives
it), or replays the actions of ``inputs``.
"""

from __future__ import annotations

import errno
import math
import signal
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import ExitStack, contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import neo4j

from mhbp.body import load_body
from mhbp.config.engine_tables import complete as complete_engine_settings
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, GraphError, LogError, MhbpError, Neo4jUnavailableError, RegistryError
from mhbp.graphdb.connect import driver_or_open
from mhbp.outputs import OutputClaim, claim_output
from mhbp.registry import ENGINES, load_spec
from mhbp.run.graph_sink import GraphSink, GraphSinkFactory, live_graph_sink, no_graph_sink
from mhbp.run.header import make_header
from mhbp.run.lease import RunLease
from mhbp.run.options import check_graph_mode, check_run_id, check_seed, partial_path, resolve_config
from mhbp.run.pacing import Pacer
from mhbp.run.session import Session
from mhbp.run.stats import AgentStats
from mhbp.run.tutor import TutorServer
from projections.graph import GraphProjector
from projections.project import project_log
from recorders.events import Event, RunEnded, RunStarted
from recorders.writer import LogWriter

__all__ = ["RecordResult", "Recording", "external_driver", "open_recording", "partial_path", "record", "resolve_config"]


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
    stop_signal: int | None = None
    """The signal that ended an interrupted run (SIGINT, SIGTERM or SIGHUP), else None."""

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second."""
        return (self.stats.sim_ns / 1e9) / self.wall_seconds if self.wall_seconds > 0 else math.inf


Drive = Callable[[Session], None]
"""What runs an open recording's loop: ``Session.run``, or a driver that steps it (``Session.step``/``act``)."""


@dataclass
class Recording:
    """An open recording (:func:`open_recording`): its session, header and partial log; ``result`` once closed."""

    session: Session
    header: RunStarted
    partial: Path
    result: RecordResult | None = None


def external_driver(config: RunConfig) -> Drive | None:
    """The driver of a run whose extra engine takes its actions from outside (its class's ``driver``,
    a ``"module:function"`` of mHBP's own code, never a config's), None for a run that needs none;
    one with no driver (``gym``) is refused: only a Gymnasium agent can drive it."""
    for spec in config.engines.extra:
        try:
            cls = ENGINES.get(spec)
        except RegistryError as exc:  # the same words as the config's own check of engines.extra
            raise ConfigError(f"engines.extra: {exc.message}", hint=exc.hint) from None
        if not hasattr(cls, "wants_action"):
            continue
        target = getattr(cls, "driver", None)
        if target is None:
            raise ConfigError(f"engine '{spec}' takes its actions from an agent outside mHBP, so 'mhbp record' cannot run it",
                              hint="drive it through the Gymnasium environments ('import mhbp.gym'), "
                                   "or replay or re-record one of their logs")
        return load_spec(target, where=f"engine '{spec}' driver")
    return None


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
    graph_sink: GraphSinkFactory | None = None,
    graph: str = "live",
    force: bool = False,
    drive: Drive | None = None,
) -> RecordResult:
    """Record one run; see the module docstring. ``driver``/``database`` default to ``resolve_settings()``
    (opened only when the run writes a graph). ``drive`` runs the loop (default ``Session.run``, or the
    :func:`external_driver` of an engine driven from outside when ``inputs`` holds no actions).

    ``run_id`` replaces the derived run id (two recordings with the same id and inputs give the same
    bytes). ``inputs`` replaces the human tutor's socket with another :class:`~mhbp.run.inputs.InputSource`
    (e.g. :class:`~mhbp.run.inputs.LogInputSource` to re-apply a log's tutor input). ``observers``
    watch the run. ``graph`` says when the Neo4j graph is built: ``live``, ``after`` or ``none``
    (module doc); ``graph_sink`` replaces the sink ``graph`` picks (see :mod:`mhbp.run.graph_sink`:
    a factory other than :func:`~mhbp.run.graph_sink.no_graph_sink` gets a driver and the lease).
    ``force`` replaces an existing log at ``out`` (or a stale ``out.partial``) when the run ends."""
    if drive is None and inputs is None:
        drive = external_driver(config)
    with open_recording(config, seed, out=out, realtime=realtime, driver=driver, database=database, on_step=on_step,
                        on_start=on_start, stop=stop, tutor_announce=tutor_announce, handle_sigint=handle_sigint,
                        run_id=run_id, inputs=inputs, observers=observers, graph_sink=graph_sink, graph=graph,
                        force=force) as recording:
        if drive is None:
            recording.session.run()
        else:
            drive(recording.session)
    assert recording.result is not None
    return recording.result


@contextmanager
def open_recording(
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
    graph_sink: GraphSinkFactory | None = None,
    graph: str = "live",
    force: bool = False,
) -> Iterator[Recording]:
    """A recording held open for the ``with`` block, which runs its session's loop (see :func:`record`
    for the arguments); when the block ends the log is closed (a loop still going is interrupted
    first) and ``Recording.result`` set. An exception from the block ends the log as :func:`record` does."""
    check_seed(seed)
    if run_id is not None:
        check_run_id(run_id)
    check_graph_mode(config, graph)
    config = complete_engine_settings(config)  # the header carries every extra engine's settings
    body = load_body(config.body.path)
    header = make_header(config, seed, body, run_id)
    target = Path(out) if out is not None else Path.cwd() / f"{header.run_id}.mcap"
    custom = graph_sink is not None and graph_sink is not no_graph_sink
    needs_graph = custom or graph == "after" or (graph_sink is None and graph == "live")
    with claim_output(target, force=force, error=LogError, stale_hint=_stale_hint) as claim, ExitStack() as lease:
        args = (config, seed, body, header, graph, realtime, on_step, on_start, stop, tutor_announce, handle_sigint, inputs, observers)
        if not needs_graph:
            sink = no_graph_sink(run_id=header.run_id, mode=graph)
            driver = database = None
        else:
            driver, database = lease.enter_context(_graph_lease(driver, database, header.run_id))
            if custom:
                sink = graph_sink(driver, database, header.run_id, key=None)
            elif graph == "live":
                sink = live_graph_sink(driver, database, header.run_id)
            else:  # after: the finished log's projection replaces the graph of the run id
                GraphProjector(driver, database=database).drop(header.run_id)
                sink = no_graph_sink(run_id=header.run_id, mode=graph)
        with _recording(claim, sink, driver, database, *args) as recording:
            yield recording


def _stale_hint(partial: Path, out: Path) -> str:
    return (f"a recording into it was killed or crashed: recover its events with 'mhbp log recover {partial} OUT', "
            "delete it, or add --force to record over it")


@contextmanager
def _graph_lease(driver: Any, database: str | None, run_id: str) -> Iterator[tuple[Any, str]]:
    """A driver (the caller's, or one opened from the settings and closed after) and the lease on
    ``run_id`` in its graph, for a run that writes the graph (a second one is refused here)."""
    driver, database, own_driver = driver_or_open(driver, database)
    try:
        lease = RunLease(driver, database, run_id)
        lease.acquire()  # before the run's graph is dropped: a second recording of the run id stops here
        try:
            yield driver, database
        finally:
            lease.release()
    finally:
        if own_driver:
            driver.close()


@contextmanager
def _recording(
    claim: OutputClaim, sink: GraphSink, driver: Any, database: str | None,
    config: RunConfig, seed: int, body: Any, header: RunStarted, graph: str, realtime: bool, on_step: Callable[[AgentStats], None] | None,
    on_start: Callable[[RunStarted, Path], None] | None, stop: Callable[[], bool] | None, tutor_announce: Path | None,
    handle_sigint: bool, inputs: Any, observers: Iterable[object],
) -> Iterator[Recording]:
    """The run itself, with its output claimed and its graph sink made (see :func:`open_recording`)."""
    partial = claim.partial
    tutor_ctx: Any = nullcontext(None)
    if config.tutor.kind == "human" and inputs is None:
        tutor_ctx = TutorServer(header.run_id, announce=tutor_announce)
    with _interrupt_flag(handle_sigint) as interrupted, tutor_ctx as server:
        late = _LateSink()
        pacer = Pacer() if realtime else None
        session = Session(
            config, seed, body, header, writer=late, graph_sink=sink,
            inputs=inputs if inputs is not None else server, stop=_any_of(interrupted, stop),
            pace=pacer, on_step=on_step, observers=observers,
        )
        try:
            writer = late.inner = LogWriter(partial, header, flush_seconds=config.run.flush_seconds)
        except OSError as exc:
            raise LogError(f"cannot start the log {partial}: {exc.strerror or exc}", hint="free some space or choose another -o") from None
        claim.keep = True  # from here on a crash leaves the readable partial log
        attach = getattr(sink.projector, "attach", None)
        if attach is not None:
            attach(writer)  # the live graph applies only what this log has on disk
        if on_start is not None:
            on_start(header, partial)
        wall0 = time.perf_counter()
        if pacer is not None:
            pacer.wall0 = wall0
        recording = Recording(session, header, partial)
        try:
            yield recording  # the block runs the loop
            stats = session.stats if session.loop_ended else session.interrupt()
        except GeneratorExit:  # an open recording dropped without closing (garbage collected): as a crash
            writer.abandon()
            raise
        except BaseException as exc:
            failure = _io_failure(exc, partial, writer)
            if failure is None:
                reason = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"error: {type(exc).__name__}: {exc}"
                _close(writer, session, sink, RunEnded(t_ns=session.time_ns, reason=reason[:500]))
                if isinstance(exc, KeyboardInterrupt):
                    claim.commit()
                raise
            _end_after(failure, writer, session, sink, RunEnded(t_ns=session.time_ns, reason=f"error: {failure}"[:500]))
            raise failure from None
        try:
            graph_failure = _close(writer, session, sink, session.ended_event())
        except BaseException as exc:
            failure = _io_failure(exc, partial, writer)
            if failure is None:
                raise
            _end_after(failure, writer, session, sink, None)
            raise failure from None
        wall = time.perf_counter() - wall0
    out = claim.commit()
    if graph_failure is not None:
        raise graph_failure  # the log is complete and has its name: one line, non-zero exit
    graph_seconds = 0.0
    if graph == "after":
        start = time.perf_counter()
        project_log(out, {"graph": GraphProjector(driver, database=database)})
        graph_seconds = time.perf_counter() - start
    recording.result = RecordResult(out, header, stats, wall, session.flush_seconds, completed=stats.ended == "completed",
                                    graph=graph, graph_seconds=graph_seconds,
                                    stop_signal=interrupted.signum if stats.ended != "completed" else None)


def _close(writer: LogWriter, session: Session, sink: GraphSink, ended: RunEnded, *, graph: bool = True) -> GraphError | None:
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
        close = getattr(sink.projector, "close", None)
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
            f"the disk is full: the recording stopped at event {writer.count}, of which {writer.durable} reached the disk "
            f"and are kept in the partial log {partial}",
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


def _end_after(failure: MhbpError, writer: LogWriter, session: Session, sink: GraphSink, ended: RunEnded | None) -> None:
    """Finish the log after ``failure``, never through the graph: on a full disk write nothing more
    (what is on disk stays readable), else append ``ended`` and the footer when the disk takes them.
    The live graph's thread is stopped either way (its own failure is part of ``failure``)."""
    try:
        if isinstance(failure, LogError) or ended is None:
            writer.abandon()
            return
        try:
            _close(writer, session, sink, ended, graph=False)
        except OSError:
            writer.abandon()
    finally:
        close = getattr(sink.projector, "close", None)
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


_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""Ctrl-C, what ``kill``, ``timeout`` and ``docker stop`` send, and a closed terminal: each ends a
recording cleanly."""


class _StopFlag:
    """Called: has a stop signal come? ``signum``: which one came first."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def __call__(self) -> bool:
        return self.signum is not None


@contextmanager
def _interrupt_flag(enabled: bool):
    """A first Ctrl-C, SIGTERM or SIGHUP asks the loop to stop at the next micro-action boundary
    (the log gets its ``run_ended`` and footer); a second one raises. The flag's ``signum`` is the
    first signal's number."""
    flag = _StopFlag()
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def handler(signum: int, frame: Any) -> None:
        if flag():
            raise KeyboardInterrupt
        flag.signum = signum

    previous = {sig: signal.signal(sig, handler) for sig in _STOP_SIGNALS}
    try:
        yield flag
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
