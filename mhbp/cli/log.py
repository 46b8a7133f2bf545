"""``mhbp log``: look into an MCAP event log (info, cat) and repair a truncated one (recover)."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import RegistryError, did_you_mean

log_app = typer.Typer(
    name="log",
    help=(
        "Inspect and repair the MCAP event logs that 'mhbp record' writes. A log is the single "
        "source of truth of a run: a run header, then one event for everything the agent did, "
        "perceived or was told, in simulation-time order. Any MCAP tool (the mcap CLI, Foxglove) "
        "can open it too."
    ),
    no_args_is_help=True,
)

_FILE = typer.Argument(..., help="An .mcap log written by 'mhbp record' (complete or truncated).", show_default=False)


@log_app.command("info")
@one_line_errors
def info(file: Path = _FILE) -> None:
    """Summarise a log: run header, events per kind, simulated duration, complete or truncated.

    A log whose writer was killed has no footer: it is reported as "truncated after event N",
    with the number of events that are still readable. A log this mHBP cannot read (an unknown
    event kind, a newer schema version) is summarised, then refused with a non-zero exit.
    """
    # deferred: command body; 'mhbp --help' stays fast
    from recorders.reader import open_log
    from recorders.versions import version_mismatches

    reader = open_log(file)
    header, status = reader.header, reader.status()
    typer.echo(f"log:         {file} ({file.stat().st_size} bytes)")
    typer.echo(f"status:      {status.message}")
    typer.echo(f"run:         {header.run_id} (experiment {header.experiment}, seed {header.seed})")
    typer.echo(f"body:        {header.body_name} (sha256 {header.body_sha256[:16]}…)")
    typer.echo(
        f"simulation:  t={header.t_ns / 1e9:.3f} s to {status.last_t_ns / 1e9:.3f} s "
        f"({(status.last_t_ns - header.t_ns) / 1e9:.3f} s)"
    )
    typer.echo(f"schema:      version {header.schema_version}")
    typer.echo("versions:    " + ", ".join(f"{k} {v}" for k, v in sorted(header.versions.items())))
    for line in version_mismatches(header.versions):
        typer.echo(f"  differs:   {line}")
    typer.echo(f"events:      {status.count}")
    for kind, count in status.kinds.items():
        typer.echo(f"  {kind:<24}{count:>10}")
    _check_decodable(reader)


def _check_decodable(reader) -> None:  # noqa: ANN001 - recorders.reader.LogReader, imported lazily
    """Decode every event, as ``cat`` and ``project`` do: an unknown kind, a newer schema version or
    an out-of-bounds value (see ``recorders.events.check_bounds``) fails here, naming the event (the
    summary above stays readable), instead of in the next command that reads the log."""
    for _ in reader.indexed():
        pass


@log_app.command("cat")
@one_line_errors
def cat(
    file: Path = _FILE,
    kind: list[str] = typer.Option(
        None, "--kind", "-k", help="Only events of this kind (e.g. decision_made); repeat for several."
    ),
    as_json: bool = typer.Option(
        False,
        "--json",
        help='One JSON object per line: {"event": <the canonical JSON of the event>, "index": N, "kind": K}.',
    ),
) -> None:
    """Print the events of a log, one line each, in log order: index, simulation time, kind, fields.

    With --json each line is machine-readable instead. On a truncated log every readable event
    is printed and a note on stderr says where the log stops.
    """
    # deferred: command body; 'mhbp --help' stays fast
    from recorders.events import EVENT_TYPES, encode
    from recorders.reader import open_log

    wanted = set(kind or ())
    for name in sorted(wanted):
        if name not in EVENT_TYPES:
            raise RegistryError(
                f"unknown event kind '{name}' for --kind{did_you_mean(name, EVENT_TYPES.keys())}",
                hint="kinds: " + ", ".join(sorted(EVENT_TYPES)),
            )
    reader = open_log(file)
    lines = []
    for index, event in reader.indexed():
        if wanted and event.KIND not in wanted:
            continue
        canonical = encode(event).decode()
        if as_json:
            lines.append(f'{{"event":{canonical},"index":{index},"kind":{json.dumps(event.KIND)}}}')
        else:
            fields = json.loads(canonical)
            fields.pop("t_ns", None)
            fields.pop("v", None)
            compact = json.dumps(fields, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
            lines.append(f"{index:>7} {event.t_ns / 1e9:>12.6f}s {event.KIND:<22} {compact}")
    _emit(lines)
    status = reader.status()
    if not status.complete:
        typer.echo(f"note: {status.message}", err=True)


@log_app.command("recover")
@one_line_errors
def recover(
    source: Path = typer.Argument(..., help="The truncated log to read (it is never modified).", show_default=False),
    target: Path = typer.Argument(..., help="Where to write the complete log.", show_default=False),
    force: bool = typer.Option(False, "--force", help="Replace TARGET if it exists (never SOURCE)."),
) -> None:
    """Rewrite a truncated log (its writer was killed) as a complete one, keeping every readable event.

    The new file is written next to TARGET under a temporary name and renamed only when it is
    complete, so a failure (a full disk) leaves no partial output and an earlier TARGET as it was.
    No run_ended event is invented. The side journal (SOURCE.journal), which holds the events
    synced after the last whole chunk, counts only if it belongs to this log and is intact; a
    journal of another run, a damaged one or one of an earlier mHBP is refused (the read: line says
    why) and the log is recovered from its own chunks only.
    """
    # deferred: command body; 'mhbp --help' stays fast
    from recorders.recovery import recover as rewrite

    before, after = rewrite(source, target, force=force)
    typer.echo(f"read:    {source}: {before.message}")
    typer.echo(f"wrote:   {target}: {after.message}")


def _emit(lines: list[str]) -> None:
    """Print lines; a closed pipe (``| head``) ends quietly instead of with a traceback."""
    try:
        for line in lines:
            typer.echo(line)
        sys.stdout.flush()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        raise typer.Exit(code=0) from None


def register(app: typer.Typer) -> None:
    """Add ``mhbp log info|cat|recover`` to the root app."""
    app.add_typer(log_app, name="log")
