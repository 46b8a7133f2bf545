"""``mhbp project`` (log → Neo4j graph and Parquet tables) and ``mhbp graph`` (look at one run's graph)."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.errors import ConfigError, MhbpError

graph_app = typer.Typer(
    name="graph",
    help=(
        "Look at one run's episode graph in Neo4j (the one 'mhbp project' builds): its fingerprint, "
        "its node and relationship counts, or delete it. Neo4j is the server named by NEO4J_URI / "
        "NEO4J_USERNAME / NEO4J_PASSWORD, else the local one of 'mhbp db'."
    ),
    no_args_is_help=True,
)

_RUN = typer.Argument(..., help="The run id (as shown by 'mhbp log info LOG' or printed by 'mhbp project').",
                      show_default=False)


def _fail(exc: MhbpError) -> None:
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code=exc.exit_code)


def _driver():  # noqa: ANN202 - neo4j.Driver, imported lazily
    from mhbp.graphdb.connect import open_driver, resolve_settings

    settings = resolve_settings()
    return open_driver(settings), settings.database


def _project(
    log: Path = typer.Argument(..., help="An .mcap log written by 'mhbp record' (complete or truncated).",
                               show_default=False),
    neo4j: bool = typer.Option(True, "--neo4j/--no-neo4j", help="Project into the Neo4j episode graph."),
    tables: Path | None = typer.Option(None, "--tables", metavar="DIR",
                                       help="Also write Parquet tables (one file per table and run) into DIR."),
    batch_size: int = typer.Option(2000, "--batch-size", min=1, help="Graph events per write transaction."),
    progress: bool = typer.Option(True, "--progress/--no-progress", help="Show a progress bar on stderr."),
) -> None:
    """Replay a log into the Neo4j episode graph and/or Parquet tables.

    Every event is decoded first, so a bad or newer-version log is refused before anything is
    written. Projection resumes where a previous, interrupted one stopped; a run that is already
    fully projected is left alone. A truncated log is projected up to its last whole event.
    Many runs live side by side: nodes are keyed by (run, id).
    """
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
            from projections.graph import GraphProjector

            driver, database = _driver()
            projectors["graph"] = GraphProjector(driver, database, batch_size=batch_size)
        if tables is not None:
            projectors["tables"] = TableProjector(tables)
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
            _print_graph(driver, database, result.run_id, graph_before)
        if tables is not None:
            counts = projectors["tables"].counts(result.run_id)
            from projections.table_schema import TABLE_KINDS

            typer.echo(f"tables in {tables} (total, written now):")
            for table, kind in TABLE_KINDS.items():
                typer.echo(f"  {table:<20} {counts[kind]:>8} rows{_delta(counts[kind], rows_before.get(kind, 0))}")
    finally:
        if driver is not None:
            driver.close()


def _delta(now: int, before: int) -> str:
    return f" (+{now - before})" if now != before else ""


def _print_graph(driver, database: str, run_id: str,  # noqa: ANN001
                 before: tuple[dict[str, int], dict[str, int]] | None = None) -> None:
    from projections.fingerprint import graph_stats

    labels, types = graph_stats(driver, database, run_id)
    old_labels, old_types = before if before is not None else (labels, types)
    typer.echo(f"graph ({database}){' (total, written now)' if before is not None else ''}:")
    for label, n in labels.items():
        typer.echo(f"  {':' + label:<20} {n:>8} nodes{_delta(n, old_labels.get(label, 0))}")
    for rel, n in types.items():
        typer.echo(f"  {'[:' + rel + ']':<20} {n:>8} relationships{_delta(n, old_types.get(rel, 0))}")


def _fingerprint(run: str = _RUN) -> None:
    """Print the canonical SHA-256 of one run's graph.

    It covers labels, node keys, properties and relationships (type and both end keys), not
    Neo4j's internal ids or the write order, and not the run id itself: the same events give
    the same fingerprint however and whenever they were projected.
    """
    from projections.fingerprint import graph_fingerprint, graph_stats

    driver, database = _driver()
    try:
        labels, _ = graph_stats(driver, database, run)
        if not labels:
            raise ConfigError(f"run {run!r} is not in the graph ({database}); project its log with 'mhbp project LOG'")
        typer.echo(graph_fingerprint(driver, database, run))
    finally:
        driver.close()


def _stats(run: str = _RUN) -> None:
    """Count one run's nodes per label and relationships per type."""
    driver, database = _driver()
    try:
        from projections.fingerprint import graph_stats

        labels, _ = graph_stats(driver, database, run)
        if not labels:
            raise ConfigError(f"run {run!r} is not in the graph ({database}); project its log with 'mhbp project LOG'")
        typer.echo(f"run: {run}")
        _print_graph(driver, database, run)
    finally:
        driver.close()


def _drop(run: str = _RUN) -> None:
    """Delete one run's nodes and relationships (in bounded transactions); other runs are untouched."""
    from projections.fingerprint import graph_drop

    driver, database = _driver()
    try:
        n = graph_drop(driver, database, run)
        typer.echo(f"deleted {n} nodes of run {run}" if n else f"run {run!r} was not in the graph: nothing deleted")
    finally:
        driver.close()


def _guarded(fn):  # noqa: ANN001, ANN202
    """The command ``fn`` with any :class:`MhbpError` turned into one line on stderr and its exit code."""
    import functools

    @functools.wraps(fn)
    def run(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        try:
            return fn(*args, **kwargs)
        except MhbpError as exc:
            _fail(exc)

    return run


def register(app: typer.Typer) -> None:
    """Add ``mhbp project`` and the ``mhbp graph`` group to the root app."""
    app.command("project")(_guarded(_project))
    graph_app.command("fingerprint")(_guarded(_fingerprint))
    graph_app.command("stats")(_guarded(_stats))
    graph_app.command("drop")(_guarded(_drop))
    app.add_typer(graph_app, name="graph")
