"""``mhbp render``: a video (H.264 MP4, or a GIF preview) of a run, re-simulated from its log."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer

from mhbp.cli._errors import one_line_errors

GIF_FPS = 10.0
GIF_SIZE = "320x240"


def register(app: typer.Typer) -> None:
    """Add ``render`` to the root app."""
    app.command("render")(render_command)


@one_line_errors
def render_command(
    target: str = typer.Argument(
        ..., metavar="LOG|EXPERIMENT",
        help="The path of an .mcap log, or an experiment name such as experiment-09 (its shipped log).",
    ),
    output: Path = typer.Option(None, "-o", "--output", help="Video file to write (default: ./<log name>.mp4, or .gif with --gif)."),
    fps: float = typer.Option(None, "--fps", help="Frames per second of the video (default 30; 10 with --gif)."),
    camera: str = typer.Option("free", "--camera", help="'free' (an outside view that frames the body) or the name of one of the model's cameras."),
    size: str = typer.Option(None, "--size", help="WIDTHxHEIGHT in pixels (default 640x480; 320x240 with --gif)."),
    t_from: float = typer.Option(None, "--from", help="Start at this simulated second (default 0)."),
    t_to: float = typer.Option(None, "--to", help="End at this simulated second (default: the end of the run)."),
    speed: float = typer.Option(1.0, "--speed", help="Simulated seconds per video second: 2 plays twice as fast, 0.5 in slow motion."),
    gif: bool = typer.Option(False, "--gif", help="Write a small animated GIF preview instead of an MP4."),
    no_overlay: bool = typer.Option(False, "--no-overlay", help="Leave out the text overlay (time, engine, macro-action, reward, decision)."),
    quality: str = typer.Option(
        "fast", "--quality",
        help="'fast' (no multisampling, shadows or reflections: about 2.5 times faster in software OpenGL) or 'high' (the body's own look).",
    ),
    workers: int = typer.Option(None, "--workers", help="Processes that draw frames at once (default: one per core); the video is the same for any number."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress; print only the result."),
    force: bool = typer.Option(False, "--force", help="Replace an existing file at -o (only once the new video is complete)."),
) -> None:
    """Render a video of a recorded run: the run is re-simulated from its log (every event checked
    against it, as 'mhbp replay' does), its frames drawn offscreen by MuJoCo (OSMesa or EGL) in
    several processes at once, with an overlay of the simulated time, the engine acting, its
    macro-action, the last reward and the Decision Engine's last outcome, and encoded as H.264 MP4
    while they are drawn. Nothing is left under the output name if it fails or is stopped (Ctrl-C,
    kill, a closed terminal); an existing file there is kept unless --force, and no Neo4j is needed. Piped, progress is one line per step every 5 % or 10 s.

    Example: mhbp render experiment-09 -o exp9.mp4 --from 5 --to 15
    """
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.view.gl import import_mujoco

    import_mujoco()  # first: MuJoCo refuses an unknown MUJOCO_GL when it is imported
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.errors import ViewError
    from mhbp.outputs import claim_output, hidden_partial
    from mhbp.replay.run import resolve_log
    from mhbp.view.frames import resimulate
    from mhbp.view.pool import RenderPool, check_workers, default_workers
    from mhbp.view.target import check_target
    from mhbp.view.video import check_quality, parse_size, render_video

    path = resolve_log(target)
    width, height = parse_size(size or (GIF_SIZE if gif else "640x480"))
    check_quality(quality)
    if workers is not None:
        check_workers(workers)  # before anything starts
    _check_camera_early(path, camera)
    fps = fps if fps is not None else (GIF_FPS if gif else 30.0)
    out = output if output is not None else Path.cwd() / f"{path.stem}.{'gif' if gif else 'mp4'}"
    check_target(out, example="run.gif" if gif else "run.mp4")
    bars = FrameBars(quiet)
    # the output is this render's from here to the end (mhbp.outputs): a second one into it is refused
    with claim_output(out, force=force, partial_of=hidden_partial, stale="replace", error=ViewError,
                      example="run.gif" if gif else "run.mp4") as claim, bars, interrupted_note(out), \
            RenderPool(workers or default_workers()) as pool:  # the pool starts while re-simulating
        resim = resimulate(path, fps=fps, speed=speed, t_from=t_from, t_to=t_to,
                           on_start=bars.start_resim, on_frame=bars.resim_frame)
        bars.start_render(resim.frames)
        result = render_video(resim, claim.path, size=(width, height), camera=camera, gif=gif, overlay=not no_overlay,
                              quality=quality, pool=pool, on_frame=bars.render_frame)
    for note in resim.notes:
        typer.echo(f"note: {note}")
    seconds = resim.frames * resim.clock.speed / resim.clock.fps
    typer.echo(f"wrote {result.path} ({result.frames} frames, {width}x{height} at {result.fps:g} fps, "
               f"{seconds:.2f} s of run {resim.header.run_id} from t={resim.clock.start_ns / 1e9:g} s, "
               f"{result.path.stat().st_size / 1e3:.0f} kB)")


@contextmanager
def interrupted_note(out: Path) -> Iterator[None]:
    """Ctrl-C, SIGTERM or SIGHUP: the same clean-up (the step under way removes what it started),
    then one line saying nothing was written and exit status 128 + the signal (130 for Ctrl-C)."""
    # deferred: command body; 'mhbp --help' stays fast
    import signal

    from mhbp.view.progress import signal_of, stop_signals  # deferred: command body

    try:
        with stop_signals():
            yield
    except KeyboardInterrupt as exc:
        signum = signal_of(exc)
        how = "" if signum == signal.SIGINT else f" ({signal.Signals(signum).name})"
        try:
            typer.echo(f"interrupted{how}: nothing written to {out}", err=True)
        except OSError:  # the terminal that was closed
            pass
        raise typer.Exit(128 + signum) from None


def _check_camera_early(path: Path, camera: str) -> None:
    """Refuse an unknown ``--camera`` before the re-simulation, from the body the log names."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.body import load_body
    from mhbp.view.video import FREE_CAMERA, check_camera
    from recorders.reader import open_log

    if camera != FREE_CAMERA:
        header = open_log(path).header
        check_camera(load_body(str(header.config.get("body", {}).get("path", "atlas"))).model, camera)


class FrameBars:
    """Two steps counted in frames, re-simulating and rendering (:class:`mhbp.view.progress.StepProgress`:
    bars on a terminal, a line every 5 % or 10 s when piped)."""

    RESIM, RENDER = "re-simulating", "rendering"

    def __init__(self, quiet: bool) -> None:
        # deferred: command body; 'mhbp --help' stays fast
        from mhbp.view.progress import StepProgress

        self.progress = StepProgress(quiet=quiet)

    def __enter__(self) -> FrameBars:
        self.progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.__exit__(*exc)

    def start_resim(self, clock: Any) -> None:
        self.progress.start(self.RESIM, clock.count)

    def resim_frame(self, k: int, t_ns: int, qpos: Any) -> None:
        self.progress.update(self.RESIM, k + 1)

    def start_render(self, frames: int) -> None:
        self.progress.start(self.RENDER, frames)

    def render_frame(self, k: int) -> None:
        self.progress.update(self.RENDER, k + 1)
