"""``mhbp replay``: re-run a recorded run from its log alone and check every event against it.

What a log gives the replay: the resolved config, the seed, the body (by name and SHA-256), the
byte-relevant package versions, and the external inputs (a human tutor's rewards and refused
messages, re-applied at the simulation time they were logged at). Everything else — babbling,
brainstorming, the scripted tutor, physics, perceptions, decisions — is computed again from the
seed and compared, event by event, with what the log holds.

Before anything runs, the body on disk must hash to the header's ``body_sha256`` and the package
versions must equal the recorded ones; otherwise the replay is refused with one message.

The graph is a sink a replay asks for (:mod:`mhbp.run.graph_sink`). By default (the in-process
episode memory) a replay writes no graph and opens no driver: no Neo4j server needs to exist. With
``memory="neo4j"`` (``--memory neo4j``) the engines read a graph, so the replay projects into a
scratch namespace of it (run key ``replay-<run id>-p<pid>``), dropped before and after, so the
graph of the recorded run is never touched, while the events it produces keep the recorded run id
and must equal the log's exactly. A divergence stops the replay at the event where it happens. A
truncated log (a killed recorder) is replayed up to its last event.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mhbp.body import load_body
from mhbp.config.engine_tables import upgrade_header_config
from mhbp.config.experiments import list_experiments
from mhbp.config.schema import config_from_dict
from mhbp.errors import LogError, ReplayMismatchError, did_you_mean
from mhbp.graphdb.connect import driver_or_open
from mhbp.paths import LOGS_DIR, REPO_ROOT, SHIPPED_LOGS_NOTE
from mhbp.replay.compare import Difference
from mhbp.replay.sink import CheckingSink, Diverged, check
from mhbp.run.header import derived_run_id, make_header
from mhbp.run.inputs import LogInputSource
from mhbp.run.options import override
from mhbp.run.graph_sink import GraphSinkFactory, graph_sink as scratch_graph_sink, no_graph_sink
from mhbp.run.session import Session
from recorders.events import Event, RunEnded, RunStarted
from recorders.reader import LogStatus, open_log
from recorders.versions import version_mismatches

SCRATCH_PREFIX = "replay-"


@dataclass
class ReplayResult:
    """The outcome of one replay."""

    path: Path
    header: RunStarted
    status: LogStatus
    logged: int
    """Events in the log (header included)."""
    compared: int
    """Events compared with the log (header included); ``logged`` when nothing diverged."""
    difference: Difference | None
    """The first divergence (``a`` = the log's value, ``b`` = the replay's), None when all match."""
    events: list[Event] = field(default_factory=list)
    """The replayed events that were compared, header first."""
    wall_seconds: float = 0.0
    notes: list[str] = field(default_factory=list)
    """Things worth saying about how the log ended (truncated, interrupted, crashed)."""

    @property
    def ok(self) -> bool:
        return self.difference is None


def scratch_run_id(run_id: str) -> str:
    """The graph run key a replay of ``run_id`` projects into: ``replay-<run id>-p<pid>``.

    The process id keeps two replays of the same log (two terminals, parallel CI jobs) out of
    each other's scratch graph; the key never reaches an event, so it cannot change a replay."""
    return f"{SCRATCH_PREFIX}{run_id}-p{os.getpid()}"


def resolve_log(target: str) -> Path:
    """``experiment-08`` → the shipped ``data/logs/experiment-08.mcap``; anything else is a path."""
    path = Path(target)
    if path.exists() or path.suffix == ".mcap" or "/" in target:
        return path
    shipped = LOGS_DIR / f"{target}.mcap"
    if shipped.exists():
        return shipped

    names = [info.name for info in list_experiments()]
    if target in names:
        if REPO_ROOT is None:
            raise LogError(f"experiment {target!r}: this installation has no shipped logs; {SHIPPED_LOGS_NOTE}",
                           hint=f"or record one: mhbp record {target} -o {target}.mcap, then mhbp replay {target}.mcap")
        raise LogError(
            f"experiment {target!r} has no shipped log ({shipped} does not exist)",
            hint=f"record it with 'mhbp ship-logs --only {target}'",
        )
    raise LogError(
        f"{target!r} is neither a log file nor an experiment name{did_you_mean(target, names)}",
        hint="give the path of an .mcap log or one of: " + ", ".join(names),
    )


def preflight(header: RunStarted, where: str) -> tuple[Any, Any]:
    """The run config and loaded body of ``header``, or :class:`ReplayMismatchError` when the
    package versions or the body differ from the recording's (checked before any replay)."""
    mismatches = version_mismatches(dict(header.versions))
    if mismatches:
        raise ReplayMismatchError(
            f"cannot replay {where}: it was recorded with other versions of the packages that decide "
            f"its bytes — {'; '.join(mismatches)}",
            hint="install the pinned versions (pip install -c constraints.txt -e .) or re-record the log",
        )
    config = config_from_dict(dict(header.config), where=f"{where} run header")
    body = load_body(config.body.path)
    if body.sha256 != header.body_sha256:
        raise ReplayMismatchError(
            f"cannot replay {where}: its body {config.body.path!r} ({body.path}) now has SHA-256 "
            f"{body.sha256}, the log was recorded with {header.body_sha256}",
            hint="restore the body file the run was recorded with, or re-record the log",
        )
    return config, body


def replay(
    path: Path,
    *,
    driver: Any = None,
    database: str | None = None,
    on_step: Callable[[Any], None] | None = None,
    keep_scratch: bool = False,
    observers: Iterable[object] = (),
    graph_sink: GraphSinkFactory | None = None,
    memory: str | None = None,
) -> ReplayResult:
    """Replay the log at ``path``; see the module docstring. Raises :class:`ReplayMismatchError`
    (before replaying) on a version or body mismatch; a divergence is in the result.
    ``memory`` chooses the engines' episode memory (``inproc`` or ``neo4j``; default the config's,
    which a header never names: both give the same events); ``graph_sink`` replaces the sink that
    choice implies (default: none for ``inproc``, the scratch graph for ``neo4j``; a factory other
    than :func:`~mhbp.run.graph_sink.no_graph_sink` gets a driver, from ``driver``/``database`` or
    ``resolve_settings()``). ``keep_scratch`` leaves the scratch graph (run key :func:`scratch_run_id`)
    for the caller to inspect and drop; ``observers`` watch the re-run (see :mod:`mhbp.run.session`;
    they see the logged header)."""
    path = Path(path)
    reader = open_log(path)
    header, status = reader.header, reader.status()
    config, body = preflight(header, str(path))
    if memory is not None:
        config = override(config, memory=memory)
    logged = list(reader.events())
    result = ReplayResult(path, header, status, len(logged), 1, None, [header])
    notes = result.notes
    if not status.complete:
        notes.append(f"the log is truncated ({status.message}); replaying up to its last event {len(logged) - 1}")

    difference = _check_header(header, config, body)
    if difference is not None:
        result.difference = difference
        return result

    ended = logged[-1] if isinstance(logged[-1], RunEnded) and len(logged) > 1 else None
    if ended is not None and ended.reason not in ("completed", "interrupted"):
        notes.append(f"the recording ended with {ended.reason!r}; replaying up to the event before it")
    elif ended is not None and ended.reason == "interrupted":
        notes.append(f"the recording was interrupted at t={ended.t_ns / 1e9:.3f} s; replaying up to there")

    if graph_sink is None:
        graph_sink = scratch_graph_sink if config.decision.memory == "neo4j" else no_graph_sink
    own_driver = False
    if graph_sink is not no_graph_sink:
        driver, database, own_driver = driver_or_open(driver, database)
    wall0 = time.perf_counter()
    try:
        result.compared, result.difference, replayed = _run(
            config, body, header, logged, ended, driver, database, on_step, keep_scratch, observers, graph_sink
        )
        result.events.extend(replayed)
    finally:
        result.wall_seconds = time.perf_counter() - wall0
        if own_driver:
            driver.close()
    return result


def _check_header(header: RunStarted, config: Any, body: Any) -> Difference | None:
    """Event 0 rebuilt from its own config, seed and body must equal the logged one; a run id
    of the derived form (``<experiment>-s<seed>-<hash>``) must also be the hash of that config
    (as logged: a header of an older form keeps the run id it was recorded with)."""
    # The bytes format (schema_version) and the versions were checked by preflight (a package a
    # version-1 log predates, such as msgspec, is not recorded there): the rest must be equal.
    rebuilt = dataclasses.replace(make_header(config, header.seed, body), run_id=header.run_id,
                                  schema_version=header.schema_version, versions=dict(header.versions))
    # a header of an older form (see engine_tables.LEGACY) is compared in the present form
    logged = dataclasses.replace(header, config=upgrade_header_config(dict(header.config)))
    try:
        check(0, logged, rebuilt)
    except Diverged as exc:
        return exc.difference
    derived = derived_run_id(header.experiment, dict(header.config), header.seed, body.sha256)
    if header.run_id != derived and header.run_id.startswith(f"{header.experiment}-s{header.seed}-"):
        return Difference(0, header.KIND, "run_id", header.run_id, derived)
    return None


def _run(
    config: Any, body: Any, header: RunStarted, logged: list[Event], ended: RunEnded | None,
    driver: Any, database: str | None, on_step: Callable[[Any], None] | None, keep_scratch: bool = False,
    observers: Iterable[object] = (),
    graph_sink: GraphSinkFactory = no_graph_sink,
) -> tuple[int, Difference | None, list[Event]]:
    """Run the agent loop against the log; returns (events compared, first difference, replayed events)."""
    sink = graph_sink(driver, database, header.run_id, key=scratch_run_id(header.run_id))
    try:
        checking = CheckingSink(logged[:-1] if ended is not None else logged)
        # the stop rule reads the session's clock; it is first called once the session exists
        stop = _stopper(checking, lambda: session.time_ns, logged, ended)
        session = Session(
            config, header.seed, body, header, writer=checking, graph_sink=sink,
            inputs=LogInputSource.from_log(logged), stop=stop, on_step=on_step, observers=observers,
        )
        try:
            session.run()
        except Diverged as exc:
            return exc.difference.index, exc.difference, checking.events
        replayed = checking.events
        if ended is not None and ended.reason in ("completed", "interrupted"):
            final = session.ended_event()
            index = checking.count
            if index < len(logged):
                try:
                    check(index, logged[index], final)
                except Diverged as exc:
                    return index, exc.difference, replayed
                session.end(index, final)  # as the recorder does when it closes the log
                return index + 1, None, [*replayed, final]
        if checking.count < len(logged) - (1 if ended is not None else 0):
            index = checking.count
            return index, Difference(index, logged[index].KIND, "<length>", logged[index].KIND, f"<{index} events>"), replayed
        return 1 + len(replayed), None, replayed
    finally:
        if not keep_scratch:
            sink.drop()


def _stopper(sink: CheckingSink, clock: Callable[[], int], logged: list[Event], ended: RunEnded | None) -> Callable[[], bool]:
    """When the replay must stop before the config's end: at the end of a truncated log, at the
    instant an interrupted recording stopped, before the event a crashed recording died on."""
    if ended is None:
        return lambda: sink.count >= len(logged)
    if ended.reason == "interrupted":
        return lambda: sink.count >= len(logged) - 1 and clock() >= ended.t_ns
    if ended.reason != "completed":
        return lambda: sink.count >= len(logged) - 1
    return lambda: False
