"""``mhbp db``: the local Neo4j server (start, stop, status, reset)."""

from __future__ import annotations

import typer

from mhbp.graphdb import server as neo4j_server
from mhbp.errors import MhbpError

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


def _fail(exc: MhbpError) -> None:
    typer.echo(f"error: {exc}", err=True)
    raise typer.Exit(code=exc.exit_code)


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
def start() -> None:
    """Start the local Neo4j in the background (installing it on first use) and wait until it answers.

    Running it again while the server runs only says so. 'mhbp db status' shows the details.
    """
    try:
        neo4j_server.start_server(progress=_echo_err)
    except MhbpError as exc:
        _fail(exc)


@db_app.command("stop")
def stop() -> None:
    """Stop the local Neo4j cleanly (the data stays)."""
    try:
        typer.echo(neo4j_server.stop_server())
    except MhbpError as exc:
        _fail(exc)


@db_app.command("status")
def status() -> None:
    """Show whether the local Neo4j runs: its URI, version, pid, data folder and log file.

    Exits 0 when it runs and 1 when it is stopped.
    """
    try:
        st = neo4j_server.server_status()
    except MhbpError as exc:
        _fail(exc)
    _print_status(st)
    if not st.running:
        raise typer.Exit(code=1)


@db_app.command("reset")
def reset(
    yes: bool = typer.Option(False, "--yes", "-y", help="Do not ask for confirmation."),
) -> None:
    """Stop the local Neo4j and delete its data folder and password: the next start begins empty."""
    try:
        cfg = neo4j_server.ServerConfig.from_env()
    except MhbpError as exc:
        _fail(exc)
    if not yes and not typer.confirm(f"Delete every graph in {cfg.data_dir}?", default=False):
        typer.echo("Nothing deleted.", err=True)
        raise typer.Exit(code=1)
    try:
        typer.echo(neo4j_server.reset_server(cfg))
    except MhbpError as exc:
        _fail(exc)


def register(app: typer.Typer) -> None:
    """Add the ``db`` group to the root app."""
    app.add_typer(db_app, name="db")
