"""Many logs read at once into the episode graph's nodes, as columns: the input of ``mhbp project --rebuild``.

Each log is read whole and checked as ``mhbp project`` checks it (header, graph options, every
event decoded, the reader's checksums and order), and more: a rebuild takes complete logs only
(a truncated one is refused, ``mhbp project`` would take its prefix), one log per run id, and node
ids unique within a run (the writer's one counter guarantees them; ``GraphProjector`` would merge
duplicates). Nothing here touches Neo4j: :mod:`projections.bulk_files` turns the result into the
bulk importer's files and :mod:`projections.bulk_finish` writes what the importer cannot.

The node rows are :mod:`projections.rows`' (the projector's own conversions), so a node imported
here holds exactly what the projector's ``SET`` writes.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import polars as pl
from recorders.events import FeedbackGiven, MacroActionCreated, PerceptionRecorded, StateCreated
from recorders.reader import open_log

from mhbp.errors import LogError
from projections.base import canonical_json, check_header, graph_options, parameters
from projections.rows import action_row, perception_row, reward_row, state_row

LABELS: dict[str, str] = {"actions": "Action", "perceptions": "Perception", "states": "State", "rewards": "Reward"}
"""Node kind (a :class:`RunGraph` frame) → its graph label."""

COLUMNS: dict[str, dict[str, str]] = {
    "actions": {"id": "long", "t_ns": "long", "engine": "string", "calls": "string", "source": "string",
                "parents": "long[]", "cost": "double", "direction": "string"},
    "perceptions": {"id": "long", "t_ns": "long", "name": "string", "value": "double", "source": "string",
                    "action_id": "long"},
    "states": {"id": "long", "t_ns": "long", "perception_ids": "long[]", "names": "string[]", "values": "double[]",
               "action_ids": "long[]"},
    "rewards": {"id": "long", "t_ns": "long", "value": "double", "source": "string", "note": "string",
                "action_id": "long"},
}
"""Columns of each node kind: the keys of :mod:`projections.rows`' rows (``id`` and every property the
projector sets), with the importer's name of the type Neo4j stores them as."""

ARRAY_DELIMITER = "\x1f"
"""Between the items of a list property in its text form (the importer's ``--array-delimiter``)."""

_DTYPES = {"long": pl.Int64(), "double": pl.Float64()}
_ITEM_TEXT: dict[str, Callable[[Any], str]] = {"long": str, "double": repr, "string": str}
"""How an item of a list is written: ``repr`` of a float is its shortest exact decimal (Java reads it back exactly)."""

_ROWS: dict[type, tuple[str, Callable[[Any], dict[str, Any]]]] = {
    MacroActionCreated: ("actions", action_row),
    PerceptionRecorded: ("perceptions", perception_row),
    StateCreated: ("states", state_row),
    FeedbackGiven: ("rewards", reward_row),
}
_TICK = 4096
"""Events between two progress reports while a log is read."""

Key = tuple[int, int]


@dataclass(frozen=True)
class RunGraph:
    """One run's graph as read from its log: the Run header, the node rows, the projection position."""

    path: Path
    run_id: str
    sequence_rel: str
    created_rel: bool
    generic_sequence: bool
    header: dict[str, Any]
    """The Run node's properties and its table 11 ``parameters``, as ``project_run`` takes them."""
    last_index: int
    """Index of the log's last event: the projection position the graph records."""
    frames: dict[str, pl.DataFrame]
    """Node kind → its rows (the columns of :data:`COLUMNS`; list properties as text)."""

    @property
    def events(self) -> int:
        return self.last_index + 1

    @property
    def nodes(self) -> int:
        """Nodes of the run's graph: 1 Run, its Parameters and one per node event."""
        return 1 + len(self.header["parameters"]) + sum(f.height for f in self.frames.values())

    def chain_tail(self) -> Key | None:
        """``(t_ns, id)`` of the last State/Reward: the end of the ``sequence_rel`` chain."""
        return _last(self.frames[k] for k in ("states", "rewards"))

    def generic_tail(self) -> Key | None:
        """The end of the ``GenericSEQUENCE`` chain (Actions, States, Rewards), or None without one."""
        return _last(self.frames[k] for k in ("actions", "states", "rewards")) if self.generic_sequence else None

    def position(self) -> dict[str, Any]:
        """The ``(:Projection {name: 'graph'})`` node that ``GraphProjector`` leaves after the whole log."""
        chain, generic = self.chain_tail(), self.generic_tail()
        return {"position": self.last_index, "chain_tail": None if chain is None else list(chain),
                "generic_tail": None if generic is None else list(generic)}


def _last(frames: Iterable[pl.DataFrame]) -> Key | None:
    keys = pl.concat([f.select("t_ns", "id") for f in frames])
    if keys.is_empty():
        return None
    row = keys.sort("t_ns", "id").row(-1)
    return int(row[0]), int(row[1])


def read_run(path: Path, on_events: Callable[[int], None] | None = None) -> RunGraph:
    """Read and check one log (see the module docstring); ``on_events(n)`` hears of every n events read."""
    path = Path(path)
    reader = open_log(path)
    head = reader.header
    where = f"{path}: run header"
    check_header(head, where)
    rel, created, generic = graph_options(head.config, where)
    status = reader.status()
    if not status.complete:
        raise LogError(
            f"{path}: {status.message}; a rebuild takes complete logs only",
            hint="make it complete with 'mhbp log recover LOG OUT' or leave it out; 'mhbp project LOG' takes it up to its last whole event",
        )
    rows: dict[str, list[dict[str, Any]]] = {kind: [] for kind in COLUMNS}
    last = -1
    for index, event in reader.indexed():  # decodes every event: the checks of 'mhbp project'
        last = index
        found = _ROWS.get(type(event))
        if found is not None:
            rows[found[0]].append(found[1](event))
        if on_events is not None and index % _TICK == _TICK - 1:
            on_events(_TICK)
    if on_events is not None:
        on_events((last + 1) % _TICK)
    frames = {kind: _frame(kind, rows[kind], path) for kind in COLUMNS}
    _check_ids(path, frames)
    header = {
        "experiment": head.experiment, "seed": head.seed, "body_name": head.body_name,
        "body_sha256": head.body_sha256, "config": canonical_json(head.config), "parameters": parameters(head.config),
    }
    return RunGraph(path, head.run_id, rel, created, generic, header, last, frames)


def _frame(kind: str, rows: list[dict[str, Any]], path: Path) -> pl.DataFrame:
    """The rows as columns; a list property as its text (items joined by :data:`ARRAY_DELIMITER`)."""
    columns = COLUMNS[kind]
    if rows and rows[0].keys() != columns.keys():  # projections.rows changed: keep the two in step
        raise LogError(f"{path}: {kind} rows have the fields {sorted(rows[0])}, the bulk columns {sorted(columns)}",
                       hint="update projections.bulk.COLUMNS with projections.rows")
    data: dict[str, list[Any]] = {}
    for name, kind_of in columns.items():
        values = [row[name] for row in rows]
        if kind_of.endswith("[]"):
            values = _array_texts(values, kind_of[:-2], f"{path}: {kind} property {name!r}")
        data[name] = values
    return pl.DataFrame(data, schema={n: _DTYPES.get(t, pl.String()) for n, t in columns.items()})


def _array_texts(lists: list[list[Any]], item: str, where: str) -> list[str]:
    text = _ITEM_TEXT[item]
    out = [ARRAY_DELIMITER.join(map(text, items)) for items in lists]
    if item == "string":  # the importer splits on the delimiter and reads an empty field as no list at all
        for items in lists:
            bad = next((s for s in items if s == "" or ARRAY_DELIMITER in s), None)
            if bad is not None:
                raise LogError(f"{where} holds the item {bad!r}, which the bulk importer cannot read back",
                               hint="project this log alone with 'mhbp project LOG'")
    return out


def _check_ids(path: Path, frames: dict[str, pl.DataFrame]) -> None:
    ids = pl.concat([f.select("id") for f in frames.values()])
    if ids.height != ids["id"].n_unique():
        twice = ids.filter(ids["id"].is_duplicated())["id"].min()
        raise LogError(
            f"{path}: node id {twice} is given to two events; a rebuild needs one node per id",
            hint="this log was not written by mHBP's writer; project it alone with 'mhbp project LOG'",
        )


PARALLEL_EVENTS = 50_000
"""Below this many events in all, the logs are read in this process (starting workers costs a second or two)."""


def read_runs(paths: Sequence[Path], on_events: Callable[[int], None] | None = None,
              workers: int | None = None) -> list[RunGraph]:
    """Read and check every log (see :func:`read_run`); two logs of one run id are refused, naming both.

    Many logs are read by ``workers`` processes at once (default: one per CPU; ``on_events`` then
    hears of each log as it is done), a single log or a small set here."""
    paths = [Path(p) for p in paths]
    sizes = [open_log(p).status().count for p in paths]
    workers = min(workers or os.cpu_count() or 1, len(paths))
    if workers < 2 or sum(sizes) < PARALLEL_EVENTS:
        runs = [read_run(p, on_events) for p in paths]
    else:
        runs = _read_in_workers(paths, sizes, workers, on_events)
    seen: dict[str, Path] = {}
    for run in runs:
        if run.run_id in seen:
            raise LogError(
                f"{run.path}: run {run.run_id!r} is also the run of {seen[run.run_id]}; a rebuild takes one log per run",
                hint="leave one of them out (the graph keys nodes by run id)",
            )
        seen[run.run_id] = run.path
    return runs


def _read_in_workers(paths: list[Path], sizes: list[int], workers: int,
                     on_events: Callable[[int], None] | None) -> list[RunGraph]:
    # deferred: only a large set of logs starts worker processes
    import concurrent.futures
    import multiprocessing

    found: list[RunGraph | None] = [None] * len(paths)
    context = multiprocessing.get_context("spawn")  # never fork a process that may hold threads (progress, driver)
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = {pool.submit(read_run, path): i for i, path in enumerate(paths)}
        try:
            for done in concurrent.futures.as_completed(futures):
                i = futures[done]
                try:
                    found[i] = done.result()
                except concurrent.futures.process.BrokenProcessPool as exc:
                    raise LogError(f"{paths[i]}: the process reading it ended unexpectedly ({exc})") from None
                if on_events is not None:
                    on_events(sizes[i])
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    return [run for run in found if run is not None]


def log_paths(items: Iterable[Path]) -> list[Path]:
    """The logs named: files as given, folders as their ``*.mcap`` files (sorted); each file once."""
    found: list[Path] = []
    seen: set[Path] = set()
    for item in items:
        item = Path(item)
        if item.is_dir():
            logs = sorted(item.glob("*.mcap"))
            if not logs:
                raise LogError(f"{item}: no *.mcap logs in this folder")
        elif item.exists():
            logs = [item]
        else:
            raise LogError(f"{item}: no such log file or folder")
        for log in logs:
            key = log.resolve()
            if key not in seen:
                seen.add(key)
                found.append(log)
    return found
