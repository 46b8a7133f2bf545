"""``mhbp export foxglove``: a run as an MCAP file that Foxglove opens in 3D, re-simulated from its log."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.cli.render import FrameBars, interrupted_note

export_app = typer.Typer(
    help="Write a recorded run in another tool's format (re-simulated from its log; no database writes of its own).",
    no_args_is_help=True,
)


def register(app: typer.Typer) -> None:
    """Add the ``export`` group to the root app."""
    app.add_typer(export_app, name="export")


@export_app.command("foxglove")
@one_line_errors
def foxglove_command(
    target: str = typer.Argument(
        ..., metavar="LOG|EXPERIMENT",
        help="The path of an .mcap log, or an experiment name such as experiment-09 (its shipped log).",
    ),
    output: Path = typer.Option(None, "-o", "--output", help="MCAP file to write (default: ./<log name>.foxglove.mcap)."),
    fps: float = typer.Option(30.0, "--fps", help="Body poses per simulated second (at least 30)."),
    t_from: float = typer.Option(None, "--from", help="Start at this simulated second (default 0)."),
    t_to: float = typer.Option(None, "--to", help="End at this simulated second (default: the end of the run)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress; print only the result."),
    force: bool = typer.Option(False, "--force", help="Replace an existing file at -o (only once the new export is complete)."),
) -> None:
    """Export a recorded run for Foxglove: the body's frame transforms (foxglove.FrameTransforms, every
    body, --fps per simulated second) and its geoms as scene primitives (foxglove.SceneUpdate), with the
    run's rewards, decisions and tutor input as plottable JSON topics and a foxglove.Log line per event.
    Open the file in Foxglove and import the layout mhbp/view/foxglove-layout.json that ships with the package (3D view, reward and
    decision plots, decision log). An existing file at -o is kept unless --force; no Neo4j is needed.

    Example: mhbp export foxglove experiment-09 -o exp9.mcap
    """
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.view.gl import import_mujoco

    import_mujoco()  # first: MuJoCo refuses an unknown MUJOCO_GL when it is imported
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.errors import ViewError
    from mhbp.outputs import claim_output, hidden_partial
    from mhbp.replay.run import resolve_log
    from mhbp.view.foxglove import MIN_FPS, export_foxglove
    from mhbp.view.frames import resimulate
    from mhbp.view.target import check_target

    if fps < MIN_FPS:
        raise ViewError(f"--fps {fps:g} is below {MIN_FPS:g} poses per simulated second", hint="use --fps 30 or more")
    path = resolve_log(target)
    out = output if output is not None else Path.cwd() / f"{path.stem}.foxglove.mcap"
    check_target(out, example="view.mcap")
    bars = FrameBars(quiet)
    # the output is this export's from here to the end (mhbp.outputs): a second one into it is refused
    with claim_output(out, force=force, partial_of=hidden_partial, stale="replace", error=ViewError,
                      example="view.mcap") as claim, bars, interrupted_note(out):
        resim = resimulate(path, fps=fps, t_from=t_from, t_to=t_to, on_start=bars.start_resim, on_frame=bars.resim_frame)
        bars.start_render(resim.frames)
        result = export_foxglove(resim, claim.path, on_frame=bars.render_frame)
    for note in resim.notes:
        typer.echo(f"note: {note}")
    per_minute = result.bytes / max(result.sim_seconds, 1e-9) * 60
    typer.echo(f"wrote {result.path} ({result.frames} poses of {resim.body.model.nbody - 1} bodies, {result.events} events, "
               f"{result.sim_seconds:.2f} s simulated; {result.bytes / 1e3:.0f} kB, {per_minute / 1e6:.2f} MB per simulated minute)")
