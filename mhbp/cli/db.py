"""``mhbp db``: the local Neo4j server (start, stop, status, reset)."""

from __future__ import annotations

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.graphdb import server as neo4j_server

db_app = typer.Typer(
    name="db",
    help=(
        "Manage the local Neo4j server that holds the episode graph. The first start downloads "
        "Neo4j Community and APOC from Maven Central into the cache folder; the server listens on "
        "127.0.0.1 only (Bolt port MHBP_BOLT_PORT, default 7687). Set NEO4J_URI / NEO4J_USERNAME / "
        "NEO4J_PASSWORD to use another Neo4j instead."
    ),
    no_args_is_help=True,
)


def _echo_err(message: str) -> None:
    typer.echo(message, err=True)


def _print_status(st: neo4j_server.ServerStatus) -> None:
    typer.echo(f"state:    {'running' if st.running else 'stopped'}")
    typer.echo(f"uri:      {st.uri}")
    typer.echo(f"version:  {st.version or '-'}")
    typer.echo(f"apoc:     {st.apoc or '-'}")
    typer.echo(f"pid:      {st.pid if st.pid is not None else '-'}")
    typer.echo(f"data:     {st.data_dir}")
    typer.echo(f"log:      {st.log}")


@db_app.command("start")
@one_line_errors
def start() -> None:
    """Start the local Neo4j in the background (installing it on first use) and wait until it answers.

    Running it again while the server runs only says so. 'mhbp db status' shows the details.
    """
    neo4j_server.start_server(progress=_echo_err)


@db_app.command("stop")
@one_line_errors
def stop() -> None:
    """Stop the local Neo4j cleanly (the data stays)."""
    typer.echo(neo4j_server.stop_server())


@db_app.command("status")
@one_line_errors
def status() -> None:
    """Show whether the local Neo4j runs: its URI, version, pid, data folder and log file.

    Exits 0 when it runs and 1 when it is stopped.
    """
    st = neo4j_server.server_status()
    _print_status(st)
    if not st.running:
        raise typer.Exit(code=1)


@db_app.command("reset")
@one_line_errors
def reset(
    yes: bool = typer.Option(False, "--yes", "-y", help="Do not ask for confirmation."),
) -> None:
    """Stop the local Neo4j and delete its data folder and password: the next start begins empty."""
    cfg = neo4j_server.ServerConfig.from_env()
    if not yes and not typer.confirm(f"Delete every graph in {cfg.data_dir}?", default=False):
        typer.echo("Nothing deleted.", err=True)
        raise typer.Exit(code=1)
    typer.echo(neo4j_server.reset_server(cfg))


def register(app: typer.Typer) -> None:
    """Add the ``db`` group to the root app."""
    app.add_typer(db_app, name="db")
