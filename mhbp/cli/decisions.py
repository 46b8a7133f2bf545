"""``mhbp decisions LOG``: print a recorded log's Decision Engine cycles like the thesis's logs."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import LogError


@one_line_errors
def decisions(
    log: Path = typer.Argument(..., help="An mHBP MCAP event log (from 'mhbp record'), complete or cut short by a crash."),
    cycles: int | None = typer.Option(
        None, "--cycles", "-n", min=1, help="Print only the first N Decision Engine cycles (default: all)."
    ),
) -> None:
    """Print the Decision Engine log of a recorded run.

    Each cycle is printed as in the thesis (figs. 43, 44, 48, 49), stamped with simulation time:
    the new State, every path found from each similar past State with its value, the number of
    similar States, and what the engine did (decided and replayed macro-actions, or could not
    decide and brainstormed, babbled or perceived more). A summary line ends the output.
    """
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.report.decision_log import Summary, decision_lines

    if not log.is_file():
        raise LogError(f"no log file at {log}", hint="give the path of an .mcap log written by 'mhbp record'")
    # deferred: command body; 'mhbp --help' stays fast
    from recorders.reader import open_log

    reader = open_log(log)
    status = reader.status()
    summary = Summary()
    lines = list(decision_lines(reader.events(), cycles, summary))  # read all before printing anything
    for text in lines:
        typer.echo(text)
    typer.echo(summary.text())
    if not status.complete:
        typer.echo(f"note: {status.message}", err=True)


def register(app: typer.Typer) -> None:
    """Add ``mhbp decisions`` to the root app."""
    app.command("decisions")(decisions)
