"""``mhbp graph``: look at one run's episode graph in Neo4j (fingerprint, stats, drop)."""

from __future__ import annotations

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import ConfigError

graph_app = typer.Typer(
    name="graph",
    help=(
        "Look at one run's episode graph in Neo4j (the one 'mhbp project' builds): its fingerprint, "
        "its node and relationship counts, or delete it. Neo4j is the server named by NEO4J_URI / "
        "NEO4J_USERNAME / NEO4J_PASSWORD, else the local one of 'mhbp db', which must be running: these "
        "commands never start it (start it with 'mhbp db start' and stop it with 'mhbp db stop')."
    ),
    no_args_is_help=True,
)

_RUN = typer.Argument(..., help="The run id (as shown by 'mhbp log info LOG' or printed by 'mhbp project').",
                      show_default=False)


def open_graph(start_local: bool = True):  # noqa: ANN202 - (neo4j.Driver, database), imported lazily
    """A driver to the configured Neo4j and its database name (the caller closes the driver).

    ``start_local`` starts a stopped local server (``mhbp project``, which writes the graph); the
    ``mhbp graph`` commands pass False: a stopped local server is said to be stopped (one line, how
    to start it), never started behind the user's back and left running to look at a graph."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.graphdb.connect import open_driver, resolve_settings

    settings = resolve_settings(start_local=start_local)
    return open_driver(settings), settings.database


def delta(now: int, before: int) -> str:
    """`` (+n)`` when a count grew by n, else nothing."""
    return f" (+{now - before})" if now != before else ""


def print_graph(driver, database: str, run_id: str,  # noqa: ANN001
                before: tuple[dict[str, int], dict[str, int]] | None = None) -> None:
    """One run's nodes per label and relationships per type (with what grew since ``before``)."""
    # deferred: command body; 'mhbp --help' stays fast
    from projections.fingerprint import graph_stats

    labels, types = graph_stats(driver, database, run_id)
    old_labels, old_types = before if before is not None else (labels, types)
    typer.echo(f"graph ({database}){' (total, written now)' if before is not None else ''}:")
    for label, n in labels.items():
        typer.echo(f"  {':' + label:<20} {n:>8} nodes{delta(n, old_labels.get(label, 0))}")
    for rel, n in types.items():
        typer.echo(f"  {'[:' + rel + ']':<20} {n:>8} relationships{delta(n, old_types.get(rel, 0))}")


@graph_app.command("fingerprint")
@one_line_errors
def fingerprint(run: str = _RUN) -> None:
    """Print the canonical SHA-256 of one run's graph.

    It covers labels, node keys, properties and relationships (type and both end keys), not
    Neo4j's internal ids or the write order, and not the run id itself: the same events give
    the same fingerprint however and whenever they were projected.
    """
    # deferred: command body; 'mhbp --help' stays fast
    from projections.fingerprint import graph_fingerprint, graph_stats

    driver, database = open_graph(start_local=False)
    try:
        labels, _ = graph_stats(driver, database, run)
        if not labels:
            raise ConfigError(f"run {run!r} is not in the graph ({database}); project its log with 'mhbp project LOG'")
        typer.echo(graph_fingerprint(driver, database, run))
    finally:
        driver.close()


@graph_app.command("stats")
@one_line_errors
def stats(run: str = _RUN) -> None:
    """Count one run's nodes per label and relationships per type."""
    driver, database = open_graph(start_local=False)
    try:
        # deferred: command body; 'mhbp --help' stays fast
        from projections.fingerprint import graph_stats

        labels, _ = graph_stats(driver, database, run)
        if not labels:
            raise ConfigError(f"run {run!r} is not in the graph ({database}); project its log with 'mhbp project LOG'")
        typer.echo(f"run: {run}")
        print_graph(driver, database, run)
    finally:
        driver.close()


@graph_app.command("drop")
@one_line_errors
def drop(run: str = _RUN) -> None:
    """Delete one run's nodes and relationships (in bounded transactions); other runs are untouched.

    Refused while a recording writes that run's graph (it holds the run's lease): the drop takes
    the lease itself for as long as it deletes."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.run.lease import RunLease
    from projections.fingerprint import graph_drop

    driver, database = open_graph(start_local=False)
    try:
        lease = RunLease(driver, database, run, hint="wait for that recording to end (or stop it), then drop its graph")
        lease.acquire()
        try:
            n = graph_drop(driver, database, run)
        finally:
            lease.release()
        typer.echo(f"deleted {n} nodes of run {run}" if n else f"run {run!r} was not in the graph: nothing deleted")
    finally:
        driver.close()


def register(app: typer.Typer) -> None:
    """Add the ``mhbp graph`` group to the root app."""
    app.add_typer(graph_app, name="graph")
