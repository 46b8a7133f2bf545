"""``mhbp project``: a log into the Neo4j episode graph and/or Parquet tables."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.cli.graph import delta, open_graph, print_graph
from mhbp.errors import ConfigError


def register(app: typer.Typer) -> None:
    """Add ``mhbp project`` to the root app."""
    app.command("project")(project_command)


@one_line_errors
def project_command(
    logs: list[Path] = typer.Argument(..., metavar="LOG|LOGS…|DIR",
                                      help="An .mcap log written by 'mhbp record' (complete or truncated); with "
                                           "--rebuild, any number of logs and folders of logs.", show_default=False),
    neo4j: bool = typer.Option(True, "--neo4j/--no-neo4j", help="Project into the Neo4j episode graph."),
    tables: Path | None = typer.Option(None, "--tables", metavar="DIR",
                                       help="Also write Parquet tables (one file per table and run) into DIR."),
    batch_size: int = typer.Option(2000, "--batch-size", min=1, help="Graph events per write transaction."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show progress on stderr."),
    rebuild: bool = typer.Option(False, "--rebuild",
                                 help="Replace the whole graph of the local Neo4j with the graph of the logs given, "
                                      "built with Neo4j's bulk importer (needs --yes)."),
    yes: bool = typer.Option(False, "--yes", "-y", help="With --rebuild: yes, replace the whole graph."),
) -> None:
    """Replay a log into the Neo4j episode graph and/or Parquet tables.

    Every event is decoded first, so a bad or newer-version log is refused before anything is
    written. Projection resumes where a previous, interrupted one stopped; a run that is already
    fully projected is left alone. A truncated log is projected up to its last whole event.
    Many runs live side by side: nodes are keyed by (run, id).

    With --rebuild, the local server's whole graph is replaced by the graph of the logs given (a
    sweep folder, say), written by Neo4j's own bulk importer: many times faster than projecting
    the logs one by one, with the same graph and the same fingerprint per run, and each run's
    position at its log's end, so 'mhbp project LOG' afterwards finds nothing to do. Every log is
    checked first (complete, untampered, one per run id); the new database is imported beside the
    old one and swapped in with a server restart, and any failure puts the old one back. It works
    on the server of 'mhbp db' only, not on one named by NEO4J_URI.
    """
    if rebuild:
        _rebuild(logs, neo4j, tables, progress, yes)
        return
    if len(logs) != 1:
        raise ConfigError(f"'mhbp project' takes one log, got {len(logs)}",
                          hint="project them one by one, or replace the whole graph with them: --rebuild --yes")
    log = logs[0]
    if log.is_dir():
        raise ConfigError(f"{log}: not a regular file but a folder; 'mhbp project' takes one log",
                          hint="give a log file, or rebuild the whole graph from the folder: --rebuild --yes")
    # deferred: command body; 'mhbp --help' stays fast
    from projections.project import project_log
    from projections.tables import TableProjector

    if not neo4j and tables is None:
        raise ConfigError("nothing to project into: --no-neo4j was given without --tables DIR")
    if tables is not None:  # a file here would fail only after the graph was written
        existing = next(p for p in (tables, *tables.parents) if p.exists())
        if not existing.is_dir():
            raise ConfigError(f"--tables {tables}: {existing} is a file, not a folder", hint="give a folder for the tables")
    projectors = {}
    driver = None
    try:
        if neo4j:
            # deferred: command body; 'mhbp --help' stays fast
            from projections.graph import GraphProjector

            driver, database = open_graph()
            projectors["graph"] = GraphProjector(driver, database, batch_size=batch_size)
        if tables is not None:
            projectors["tables"] = TableProjector(tables)
        # deferred: command body; 'mhbp --help' stays fast
        from projections.fingerprint import graph_stats
        from recorders.reader import open_log

        run_id = open_log(log).header.run_id
        graph_before = graph_stats(driver, database, run_id) if neo4j else ({}, {})
        rows_before = projectors["tables"].counts(run_id) if tables is not None else {}
        result = project_log(log, projectors, progress=progress)
        for name, why in sorted(result.rebuilt.items()):
            typer.echo(f"notice: the {name} of run {result.run_id} was not a projection of this log ({why}): "
                       "dropped and rebuilt from the log", err=True)
        if "graph" in result.rebuilt:
            graph_before = ({}, {})
        if "tables" in result.rebuilt:
            rows_before = {}
        typer.echo(f"log:    {log}")
        typer.echo(f"status: {result.status.message}")
        if not result.status.complete:
            typer.echo(f"        projecting up to its last whole event ({result.last_index})")
        typer.echo(f"run:    {result.run_id}")
        if result.already_complete:
            typer.echo(f"already projected up to event {result.last_index}: nothing to do")
        else:
            start = min(-1 if p is None else p for p in result.before.values())
            typer.echo(f"applied events {start + 1}..{result.last_index} ({result.fed} events)")
        if "graph" in projectors:
            print_graph(driver, database, result.run_id, graph_before)
        if tables is not None:
            counts = projectors["tables"].counts(result.run_id)
            # deferred: command body; 'mhbp --help' stays fast
            from projections.table_schema import TABLE_KINDS

            typer.echo(f"tables in {tables} (total, written now):")
            for table, kind in TABLE_KINDS.items():
                typer.echo(f"  {table:<20} {counts[kind]:>8} rows{delta(counts[kind], rows_before.get(kind, 0))}")
    finally:
        if driver is not None:
            driver.close()


def _rebuild(logs: list[Path], neo4j: bool, tables: Path | None, progress: bool, yes: bool) -> None:
    """``--rebuild``: see :mod:`projections.bulk_rebuild`."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.graphdb.server import ServerConfig
    from mhbp.graphdb.settings import settings_from_env

    if not neo4j or tables is not None:
        raise ConfigError("--rebuild builds the Neo4j graph only", hint="leave out --no-neo4j and --tables")
    remote = settings_from_env()
    if remote is not None:
        raise ConfigError(
            f"--rebuild replaces the database of the local server of 'mhbp db'; NEO4J_URI points at {remote.uri}, "
            "which cannot be bulk-imported from here",
            hint="unset NEO4J_URI to rebuild the local graph, or project each log with 'mhbp project LOG'",
        )
    cfg = ServerConfig.from_env()
    if not yes:
        raise ConfigError(
            f"--rebuild replaces the whole graph of the local Neo4j ({cfg.data_dir}): every run in it is deleted "
            "and the runs of the logs given take their place",
            hint="add --yes to do it",
        )
    # deferred: command body; 'mhbp --help' stays fast
    from projections.bulk_progress import rebuild_progress
    from projections.bulk_rebuild import rebuild

    shown = rebuild_progress(progress)
    try:
        result = rebuild(logs, cfg, shown)
    finally:
        shown.close()
    s = result.seconds
    typer.echo(f"rebuilt the graph of the local Neo4j ({cfg.data_dir}): it holds these runs only")
    typer.echo(f"logs:   {len(result.logs)} ({result.events:,} events)")
    typer.echo(f"runs:   {len(result.runs)}, each projected up to its log's last event")
    typer.echo(f"graph:  {result.nodes:,} nodes, {result.relationships:,} relationships")
    typer.echo(f"time:   {result.total_seconds:.1f} s ({result.events / max(result.total_seconds, 1e-9):,.0f} events/s): "
               f"reading {s['read']:.1f}, files {s['write']:.1f}, importer {s['import']:.1f} "
               f"(importing {s['import_work']:.1f}; the server's stop beside it {s['stop']:.1f}), "
               f"start {s['start']:.1f}, finishing {s['finish']:.1f} s")
