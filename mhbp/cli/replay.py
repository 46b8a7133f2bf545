"""``mhbp replay``: re-run a log from its own header and inputs and verify every event."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from mhbp.cli._errors import one_line_errors


def register(app: typer.Typer) -> None:
    """Add ``replay`` to the root app."""
    app.command("replay")(replay_command)


@one_line_errors
def replay_command(
    target: str = typer.Argument(
        ..., metavar="EXPERIMENT|LOG",
        help="An experiment name such as experiment-08 (replays the shipped data/logs/experiment-08.mcap) or the path of any .mcap log.",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar and no Decision Engine log; print only the summary and the verdict."),
    memory: str = typer.Option(
        None, "--memory",
        help="Where the replayed engines read their memory: 'inproc' (in-process, the default: no Neo4j is needed) or 'neo4j' (a scratch graph the replay writes and reads back). Both must give the log's events.",
    ),
) -> None:
    """Re-run a recorded run from its log alone (config, seed, body, recorded tutor input) and
    compare every event with the log. Prints the Decision Engine's log and a summary; exits 0 when
    every event matches, 1 with the first difference (event index, kind, field, both values)."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.replay.summary import summarize
    from mhbp.report.decision_log import decision_lines
    from mhbp.errors import ReplayMismatchError
    from mhbp.replay.run import replay, resolve_log

    path = resolve_log(target)
    progress, on_step = (None, None) if quiet else _progress(path)
    if progress is not None:
        with progress:
            result = replay(path, on_step=on_step, memory=memory)
    else:
        result = replay(path, memory=memory)
    if not quiet:
        for text in decision_lines(result.events):
            typer.echo(text)
        typer.echo("")
    typer.echo(f"replay   {result.path} (run {result.header.run_id}, experiment {result.header.experiment}, seed {result.header.seed})")
    for text in summarize(result.events).lines():
        typer.echo(text)
    for note in result.notes:
        typer.echo(f"note          {note}")
    typer.echo(f"wall          {result.wall_seconds:.1f} s")
    if result.difference is not None:
        d = result.difference
        raise ReplayMismatchError(
            f"replay of {result.path} diverged at event {d.index} ({d.kind}), field {d.field}: "
            f"the log has {d.a!r}, the replay produced {d.b!r}",
            hint=f"{d.index} of {result.logged} events matched; if behaviour changed on purpose, re-record with 'mhbp ship-logs'",
        )
    typer.echo(f"match         all {result.compared} events equal the log's")


def _progress(path: Path) -> tuple[Any, Any]:
    # deferred: command body; 'mhbp --help' stays fast
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    # deferred: command body; 'mhbp --help' stays fast
    from recorders.reader import open_log

    reader = open_log(path)
    total = max(reader.status().last_t_ns / 1e9, 1e-9)
    progress = Progress(
        TextColumn("[bold]replaying"),
        BarColumn(),
        TextColumn("{task.fields[sim]:>7.1f}/{task.total:.1f} s sim"),
        TextColumn("events {task.fields[events]}"),
        TimeElapsedColumn(),
        transient=True,
    )
    task = progress.add_task("replay", total=total, sim=0.0, events=0)
    last = [-1.0]

    def on_step(stats: Any) -> None:
        sim = stats.sim_ns / 1e9
        if sim - last[0] >= 0.5:
            last[0] = sim
            progress.update(task, completed=min(sim, total), sim=sim, events=stats.events)

    return progress, on_step
