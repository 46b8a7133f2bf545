"""Offline projection: a log file fed through one or more projectors, with a progress bar.

The log is read twice. The first pass decodes every event (and checks the header and the graph
options), so a log of an unknown schema version or with a bad event is refused before anything
is written. The second pass feeds the projectors; each skips what its tracking position says is
already applied, so projecting again after a crash resumes, and projecting a complete projection
again does nothing.

A store that is not a projection of a prefix of the log is rebuilt from scratch, with a notice in
:attr:`ProjectionResult.rebuilt`: one whose stored position is past the log's last event (a
recorder killed after its graph got ahead of its log, or a log cut short since), or one whose
contents (items per event kind) differ from the log's events up to its position (it holds events
the log lacks, e.g. another recording under the same run id) — checked for a store that writes
its data and position atomically (the graph), as the tables cut rows past their position themselves.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from recorders.events import Event, RunStarted
from recorders.reader import LogStatus, open_log

from mhbp.errors import LogError
from projections.base import Projector, check_header, graph_options
from projections.graph import GraphProjector


@dataclass(frozen=True)
class ProjectionResult:
    run_id: str
    status: LogStatus
    last_index: int
    """Index of the log's last whole event."""
    before: dict[str, int | None]
    """Projector name → its position before this pass (None: never projected)."""
    fed: int
    """Events handed to at least one projector in this pass."""
    rebuilt: dict[str, str] = field(default_factory=dict)
    """Projector name → why its store was dropped and rebuilt (it was not a projection of this log)."""

    @property
    def already_complete(self) -> bool:
        return all(p is not None and p >= self.last_index for p in self.before.values())


def project_log(
    path: Path,
    projectors: dict[str, Projector],
    *,
    progress: bool = False,
    on_event: Callable[[int, Event], None] | None = None,
) -> ProjectionResult:
    """Project the log at ``path`` into every projector; returns what was done."""
    reader = open_log(Path(path))
    header = reader.header
    where = f"{path}: run header"
    check_header(header, where)
    graph_options(header.config, where)
    status = reader.status()
    run_id = header.run_id
    with _Bar(progress) as bar:
        task = bar.add("checking", status.count)
        stored = {name: p.position(run_id) for name, p in projectors.items()}
        marks = sorted({p for p in stored.values() if p is not None})
        kinds_at: dict[int, dict[str, int]] = {}
        kinds: dict[str, int] = {}
        last_index = -1
        for index, event in reader.indexed():  # decode everything before writing anything
            last_index = index
            kinds[event.KIND] = kinds.get(event.KIND, 0) + 1
            if marks and index == marks[0]:
                kinds_at[marks.pop(0)] = dict(kinds)
            bar.advance(task)
        rebuilt = {}
        for name, projector in projectors.items():
            why = _not_a_prefix(projector, run_id, stored[name], last_index, kinds_at)
            if why is not None:
                projector.drop(run_id)
                stored[name] = None
                rebuilt[name] = why
        before = stored
        result = ProjectionResult(run_id, status, last_index, before, 0, rebuilt)
        if result.already_complete:
            return result
        start = min(-1 if p is None else p for p in before.values())
        task = bar.add("projecting", last_index - start)
        fed = 0
        for index, event in reader.indexed():
            if index == 0 or index > start:
                for projector in projectors.values():
                    projector.process_event(index, event)
                if index > start:
                    fed += 1
                    bar.advance(task)
            if on_event is not None:
                on_event(index, event)
        for projector in projectors.values():
            projector.flush()
    return ProjectionResult(run_id, status, last_index, before, fed, rebuilt)


def _not_a_prefix(projector: Projector, run_id: str, position: int | None, last_index: int,
                  kinds_at: dict[int, dict[str, int]]) -> str | None:
    """Why the store is not the projection of events ``0..position`` of the log (None: it is)."""
    if position is None:
        return None
    if position > last_index:
        return f"it holds events up to {position}, past the log's last event {last_index}"
    counts = getattr(projector, "counts", None)
    if counts is None or not getattr(projector, "atomic_position", False):
        return None  # a store whose data may run past its position (tables) cuts that itself on resume
    expected = kinds_at.get(position, {})
    for kind, have in sorted(counts(run_id).items()):
        want = expected.get(kind, 0)
        if have != want:
            return f"it holds {have} {kind} items where the log's events up to {position} make {want}"
    return None


class RenamingProjector:
    """Feeds a projector under another run key (a replay's scratch graph, a side-by-side copy).

    Only the header carries the run id, so renaming it moves the whole projection; the events
    themselves are passed on unchanged."""

    def __init__(self, inner: Any, run_id: str) -> None:
        self.inner = inner
        self.run_id = run_id

    def process_event(self, index: int, event: Event) -> None:
        if isinstance(event, RunStarted):
            event = dataclasses.replace(event, run_id=self.run_id)
        self.inner.process_event(index, event)

    def flush(self) -> None:
        self.inner.flush()


def project_events_as(driver: Any, database: str, events: Iterable[Event], run_id: str) -> int:
    """Project ``events`` (a whole log, header first) into the graph under another ``run_id``.

    The graph of ``run_id`` is dropped first; used to compare the live graph with an offline
    projection side by side. Returns the number of events fed."""
    inner = GraphProjector(driver, database=database)
    inner.drop(run_id)
    projector = RenamingProjector(inner, run_id)
    count = 0
    for index, event in enumerate(events):
        if index == 0 and not isinstance(event, RunStarted):
            raise LogError(f"event 0 is {event.KIND}, not the run header")
        projector.process_event(index, event)
        count += 1
    projector.flush()
    return count


class _Bar:
    """A rich progress bar on stderr, or nothing."""

    def __init__(self, enabled: bool) -> None:
        self._progress = None
        if enabled:
            # deferred: rich only when a progress bar is asked for
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self._progress = Progress(
                TextColumn("{task.description:>10}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                console=Console(stderr=True), transient=True,
            )

    def __enter__(self) -> _Bar:
        if self._progress is not None:
            self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._progress is not None:
            self._progress.stop()

    def add(self, name: str, total: int) -> int:
        return -1 if self._progress is None else self._progress.add_task(name, total=total)

    def advance(self, task: int) -> None:
        if self._progress is not None:
            self._progress.advance(task)
