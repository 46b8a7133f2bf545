"""The ``mhbp`` command line: the root app and the console entry point.

Each command (or command group) is one module of :mod:`mhbp.cli`, named like the command
(``ship-logs`` → ``ship_logs.py``), with a ``register(app)`` that adds it here. Errors are
reported by :mod:`mhbp.cli._errors`, the same way under ``mhbp`` and under a test's ``CliRunner``.
"""

from __future__ import annotations

import sys

import typer

from mhbp import __version__
from mhbp.cli import (
    benchmark,
    body,
    db,
    decisions,
    experiments,
    export,
    graph,
    log,
    project,
    record,
    render,
    replay,
    report,
    ship_logs,
    sweep,
    tutor,
    verify,
)
from mhbp.cli._errors import report as report_error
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


COMMANDS = (
    db, log, body, project, graph, experiments, record, tutor, decisions, replay, ship_logs, report, sweep, render, export,
    verify, benchmark,
)
"""The command modules, in the order ``mhbp --help`` lists them."""

for _module in COMMANDS:
    _module.register(app)


def main() -> None:
    """Console entry point: an :class:`MhbpError` becomes one line on stderr and its exit code."""
    try:
        # standalone_mode=False returns a command's exit code instead of exiting, and lets usage
        # errors escape as tracebacks: exit with the returned code, print usage errors as Click does.
        code = app(standalone_mode=False)
    except typer.TyperException as exc:  # Typer's (bundled) Click errors derive from it
        if hasattr(exc, "ctx"):  # a usage error: one line, what was wrong and where its help is
            where = exc.ctx.command_path if exc.ctx is not None else "mhbp"
            message = exc.format_message().strip()
            if message:  # a group called without a command has shown its help already
                typer.echo(f"error: {where}: {message} (see '{where} --help')", err=True)
        elif hasattr(exc, "show"):
            exc.show()
        else:
            typer.echo(f"error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except MhbpError as exc:  # raised outside a command (commands report their own)
        sys.exit(report_error(exc))
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(130)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)
