"""The ``mhbp`` command line. Each area registers its own commands from its ``cli_*`` module."""

from __future__ import annotations

import sys

import typer
from typer._click import exceptions as click_exceptions  # Typer's bundled Click

from mhbp import __version__
from mhbp.errors import MhbpError

app = typer.Typer(
    name="mhbp",
    help=(
        "mHBP — a simulated humanoid that learns its own body by babbling, brainstorming and "
        "deciding from an episode graph (after the thesis 'my Human Brain Project').\n\n"
        "Typical flow: record a run into an MCAP log, project the log into Neo4j and Parquet, "
        "replay it to prove it is deterministic, and report on it."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"mhbp {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
) -> None:
    """mHBP command line."""


def _register_all() -> None:
    from mhbp.cli import body as cli_body
    from mhbp.cli import db as cli_db
    from mhbp.cli import decisions as cli_decisions
    from mhbp.cli import experiments as cli_experiments
    from mhbp.cli import export as cli_export
    from mhbp.cli import graph as cli_graph
    from mhbp.cli import log as cli_log
    from mhbp.cli import replay as cli_replay
    from mhbp.cli import render as cli_render
    from mhbp.cli import report as cli_report
    from mhbp.cli import record as cli_run
    from mhbp.cli import sweep as cli_sweep

    for module in (
        cli_db, cli_log, cli_body, cli_graph, cli_experiments, cli_run, cli_decisions, cli_replay, cli_report, cli_sweep,
        cli_render, cli_export,
    ):
        module.register(app)


_register_all()


def main() -> None:
    """Console entry point: an :class:`MhbpError` becomes one line on stderr and its exit code."""
    try:
        # standalone_mode=False returns a command's exit code instead of exiting, and lets usage
        # errors escape as tracebacks: exit with the returned code, print usage errors as Click does.
        code = app(standalone_mode=False)
    except click_exceptions.UsageError as exc:
        # one line, like every other error: what was wrong, and where to read how to call it
        where = exc.ctx.command_path if exc.ctx is not None else "mhbp"
        message = exc.format_message().strip()
        if message:  # a group called without a command has shown its help already
            typer.echo(f"error: {where}: {message} (see '{where} --help')", err=True)
        sys.exit(exc.exit_code)
    except click_exceptions.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except MhbpError as exc:
        typer.echo(f"error: {exc}", err=True)
        sys.exit(exc.exit_code)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(130)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)
