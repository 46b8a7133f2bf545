"""``mhbp project --rebuild``: the local server's whole graph rebuilt from logs with Neo4j's bulk importer.

The event-sourcing "rebuild the projection from scratch", at the database's speed. In order:

1. every log is read and checked (:mod:`projections.bulk`); a bad one is refused before anything
   else happens, so the server and its database stay as they were (running or not);
2. the server is started if it is not running, and a live recording (a run lease still running) is
   refused, since the server is about to stop under it;
3. the node and relationship files are written (:mod:`projections.bulk_files`) and imported into a
   staged store (:func:`mhbp.graphdb.importer.run_import`) while the server stops; a failed import
   starts it again on the untouched database;
4. the staged store is swapped in and the server restarted on it, and :mod:`projections.bulk_finish`
   adds what the importer cannot write; any failure puts the old database back
   (:func:`mhbp.graphdb.importer.swap_in`).

The result is every run's graph exactly as ``mhbp project LOG`` builds it alone (same fingerprint),
with each run's projection position at its log's last event, so a later ``mhbp project LOG`` finds
nothing to do. Everything else in the database (other runs, leases) is gone.
"""

from __future__ import annotations

import contextlib
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from recorders.reader import open_log

from mhbp import cypher
from mhbp.errors import RunLeaseError
from mhbp.graphdb import importer
from mhbp.graphdb import server as neo4j_server
from mhbp.graphdb.connect import open_driver
from mhbp.graphdb.server import ServerConfig
from projections.bulk import RunGraph, log_paths, read_runs
from projections.bulk_files import write_files
from projections.bulk_finish import finish_graph
from projections.guard import guarded

STAGES = ("reading logs", "writing files", "importing", "starting Neo4j", "finishing")
"""What a rebuild reports progress on, in order."""


class Progress(Protocol):
    """Where a rebuild reports how far it is."""

    def stage(self, name: str, total: float) -> None:
        """A stage of :data:`STAGES` begins; ``total`` is its amount of work (events, runs, or 1)."""

    def update(self, done: float) -> None:
        """The current stage has done ``done`` of its ``total``."""

    def note(self, message: str) -> None:
        """A line for the person watching (the server's start and stop)."""


class Silent:
    """A :class:`Progress` that reports nothing."""

    def stage(self, name: str, total: float) -> None:
        pass

    def update(self, done: float) -> None:
        pass

    def note(self, message: str) -> None:
        pass


@dataclass(frozen=True)
class RebuildResult:
    runs: list[str]
    """Run ids, in the order of the logs."""
    logs: list[Path]
    events: int
    nodes: int
    relationships: int
    seconds: dict[str, float] = field(default_factory=dict)
    """Where the wall time went: ``read`` (logs), ``write`` (files), ``import`` (the importer's process;
    ``import_work`` of it is the import itself, the rest its JVM's start), ``stop`` (the server's, beside
    the import), ``start`` (the server on the new store), ``finish`` (run nodes, empty lists, schema,
    indexes; ``finish_steps`` has each), and ``wall`` (all of it)."""
    finish_steps: dict[str, float] = field(default_factory=dict)

    @property
    def total_seconds(self) -> float:
        return self.seconds["wall"]


def rebuild(logs: Sequence[Path], cfg: ServerConfig | None = None, progress: Progress | None = None,
            workers: int | None = None) -> RebuildResult:
    """Replace the local server's graph with the graph of ``logs`` (files or folders of ``*.mcap``);
    ``workers``: processes that read logs at once (default one per CPU)."""
    cfg = cfg or ServerConfig.from_env()
    progress = progress or Silent()
    seconds: dict[str, float] = {}
    paths = log_paths(logs)
    with importer.rebuild_lock(cfg) as staging:
        began = started = time.monotonic()
        total = sum(open_log(p).status().count for p in paths)
        progress.stage(STAGES[0], total)
        done = [0]

        def read(n: int) -> None:
            done[0] += n
            progress.update(done[0])

        runs = read_runs(paths, on_events=read, workers=workers)
        seconds["read"] = time.monotonic() - began
        neo4j_server.start_server(cfg, progress=progress.note)
        _refuse_live_recordings(cfg)
        files_dir = staging.files()
        try:
            began = time.monotonic()
            progress.stage(STAGES[1], len(runs))
            written = [0]

            def wrote(_run: RunGraph) -> None:
                written[0] += 1
                progress.update(written[0])

            files = write_files(runs, files_dir, on_run=wrote)
            seconds["write"] = time.monotonic() - began
            progress.stage(STAGES[2], 1.0)
            stopping = importer.Stopping(cfg, progress.note)  # beside the import: nothing can refuse the logs now
            try:
                expected = (sum(files.node_count.values()), sum(files.relationship_count.values()))
                report = importer.run_import(cfg, staging, files.nodes, files.relationships, files.multiline, expected,
                                             on_progress=progress.update)
            except BaseException as exc:
                with contextlib.suppress(BaseException):
                    stopping.wait()
                importer.restart_after_failure(cfg, exc, progress.note)
                raise
            seconds["import"], seconds["import_work"] = report.seconds, report.work_seconds
            seconds["stop"] = stopping.wait()
        finally:
            shutil.rmtree(files_dir, ignore_errors=True)

        steps: dict[str, float] = {}

        def finish() -> None:
            progress.stage(STAGES[4], 1.0)
            settings = neo4j_server.local_settings(start=False, cfg=cfg)
            driver = open_driver(settings)
            try:
                steps.update(finish_graph(driver, settings.database, runs))
            finally:
                driver.close()
            progress.update(1.0)

        progress.stage(STAGES[3], 1.0)
        seconds.update(importer.swap_in(cfg, staging, finish, note=progress.note, stopped=True))
        seconds["wall"] = time.monotonic() - started
    return RebuildResult(
        runs=[r.run_id for r in runs], logs=[r.path for r in runs], events=sum(r.events for r in runs),
        nodes=sum(r.nodes for r in runs) + len(runs), relationships=sum(files.relationship_count.values()), seconds=seconds,
        finish_steps=steps,
    )


def _refuse_live_recordings(cfg: ServerConfig) -> None:
    settings = neo4j_server.local_settings(start=False, cfg=cfg)
    driver = open_driver(settings)
    try:
        records, _, _ = guarded(lambda: driver.execute_query(cypher.load("bulk_live_leases"), database_=settings.database),
                                "looking for live recordings")
    finally:
        driver.close()
    if records:
        first = records[0]
        raise RunLeaseError(
            f"run {first['run']!r} is being recorded into the local Neo4j right now (its lease runs "
            f"{max(0, int(first['left_ms'])) / 1000:.0f} s more{f', and {len(records) - 1} more runs' if len(records) > 1 else ''}); "
            "a rebuild would stop the server under it",
            hint="wait for the recording to end, then rebuild",
        )
