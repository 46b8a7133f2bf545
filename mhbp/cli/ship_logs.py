"""``mhbp ship-logs``: re-record the shipped logs and their golden dumps."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors


def register(app: typer.Typer) -> None:
    """Add ``ship-logs`` to the root app."""
    app.command("ship-logs")(ship_logs_command)


@one_line_errors
def ship_logs_command(
    only: list[str] = typer.Option(None, "--only", help="Re-record only this experiment (repeatable), e.g. --only experiment-08."),
    out_dir: Path = typer.Option(None, "--out-dir", help="Folder to write the logs to (default: the repository's data/logs)."),
) -> None:
    """Re-record the shipped logs data/logs/<experiment>.mcap with their fixed seed, scripted tutor
    and simulated length (see mhbp/replay/shipped.py). Run it when behaviour changed on purpose; the
    reproducibility tests then check the new logs replay exactly."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.replay.shipped import ship

    for line in ship(only=only or None, out_dir=out_dir, echo=typer.echo):
        typer.echo(line)
