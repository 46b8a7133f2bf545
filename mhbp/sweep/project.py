"""``mhbp sweep --project``: every finished log of a sweep folder into Neo4j and Parquet.

Each log goes through the existing projectors (the graph projector in batched transactions, the
table projector into ``DIR/tables``); both keep a tracking position, so a projection stopped
half-way resumes and a log projected already is left alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mhbp.graphdb.connect import open_driver, resolve_settings
from mhbp.sweep import manifest as mf
from projections.graph import GraphProjector
from projections.project import project_log
from projections.tables import TableProjector

TABLES = "tables"


@dataclass(frozen=True)
class ProjectSummary:
    logs: int
    already: int
    """Logs that both projections held completely already."""
    events: int
    """Events applied by this pass."""


def done_logs(out_dir: Path, doc: dict[str, Any]) -> list[Path]:
    """The logs of the manifest's finished tasks, in task order."""
    return [mf.log_path(out_dir, t["run_id"]) for t in doc["tasks"] if t["status"] == "done"]


def project_sweep(
    out_dir: Path,
    *,
    neo4j: bool = True,
    tables: bool = True,
    batch_size: int = 2000,
    progress: bool = True,
    echo: Callable[[str], None] = print,
) -> ProjectSummary:
    """Project the sweep's finished logs; returns how much was done."""
    out_dir = Path(out_dir)
    logs = done_logs(out_dir, mf.load(out_dir))
    driver = database = None
    if neo4j:
        settings = resolve_settings()
        driver, database = open_driver(settings), settings.database
    try:
        already = events = 0
        bar = _bar(progress, len(logs))
        with bar if bar is not None else _Null():
            task = bar.add_task("projecting", total=len(logs)) if bar is not None else None
            for path in logs:
                projectors: dict[str, Any] = {}
                if driver is not None:
                    projectors["graph"] = GraphProjector(driver, database, batch_size=batch_size)
                if tables:
                    projectors["tables"] = TableProjector(out_dir / TABLES)
                result = project_log(path, projectors)
                already += result.already_complete
                events += result.fed
                if bar is not None:
                    bar.advance(task)
        where = " and ".join([*(["Neo4j"] if neo4j else []), *([f"{out_dir / TABLES}"] if tables else [])])
        echo(f"projected {len(logs)} log(s) into {where}: {events} event(s) applied, {already} log(s) already complete")
        return ProjectSummary(logs=len(logs), already=already, events=events)
    finally:
        if driver is not None:
            driver.close()


def project_tables(out_dir: Path, progress: bool = False) -> ProjectSummary:
    """Only the Parquet tables (what ``mhbp report DIR`` needs), quietly."""
    return project_sweep(out_dir, neo4j=False, tables=True, progress=progress, echo=lambda _: None)


def _bar(enabled: bool, total: int) -> Any:
    if not enabled or total == 0:
        return None
    # deferred: rich only when a progress bar is asked for
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                    console=Console(stderr=True), transient=True)


class _Null:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None
