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
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bars; print only the result."),
    force: bool = typer.Option(False, "--force", help="Replace an existing file at -o (only once the new video is complete)."),
) -> None:
    """Render a video of a recorded run: the run is re-simulated from its log (every event checked
    against it, as 'mhbp replay' does), each frame rendered offscreen by MuJoCo (OSMesa or EGL) with
    an overlay of the simulated time, the engine acting, its macro-action, the last reward and the
    Decision Engine's last outcome, and encoded as H.264 MP4. Nothing is left under the output name
    if it fails or is interrupted; an existing file there is kept unless --force, and no Neo4j is needed.

    Example: mhbp render experiment-09 -o exp9.mp4 --from 5 --to 15
    """
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.errors import ViewError
    from mhbp.outputs import claim_output, hidden_partial
    from mhbp.replay.run import resolve_log
    from mhbp.view.frames import resimulate
    from mhbp.view.video import parse_size, render_video

    path = resolve_log(target)
    width, height = parse_size(size or (GIF_SIZE if gif else "640x480"))
    _check_camera_early(path, camera)
    fps = fps if fps is not None else (GIF_FPS if gif else 30.0)
    out = output if output is not None else Path.cwd() / f"{path.stem}.{'gif' if gif else 'mp4'}"
    bars = FrameBars(quiet)
    # the output is this render's from here to the end (mhbp.outputs): a second one into it is refused
    with claim_output(out, force=force, partial_of=hidden_partial, stale="replace", error=ViewError,
                      example="run.mp4") as claim, bars, interrupted_note(out):
        resim = resimulate(path, fps=fps, speed=speed, t_from=t_from, t_to=t_to,
                           on_start=bars.start_resim, on_frame=bars.resim_frame)
        bars.start_render(resim.frames)
        result = render_video(resim, claim.path, size=(width, height), camera=camera, gif=gif,
                              overlay=not no_overlay, on_frame=bars.render_frame)
    for note in resim.notes:
        typer.echo(f"note: {note}")
    seconds = resim.frames * resim.clock.speed / resim.clock.fps
    typer.echo(f"wrote {result.path} ({result.frames} frames, {width}x{height} at {result.fps:g} fps, "
               f"{seconds:.2f} s of run {resim.header.run_id} from t={resim.clock.start_ns / 1e9:g} s, "
               f"{result.path.stat().st_size / 1e3:.0f} kB)")


@contextmanager
def interrupted_note(out: Path) -> Iterator[None]:
    """Ctrl-C: one line saying nothing was written, exit status 130."""
    try:
        yield
    except KeyboardInterrupt:
        typer.echo(f"interrupted: nothing written to {out}", err=True)
        raise typer.Exit(130) from None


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
    """Two rich progress bars: re-simulating (frames taken) and rendering (frames encoded)."""

    def __init__(self, quiet: bool) -> None:
        self.progress: Any = None
        self._resim = self._render = None
        if not quiet:
            # deferred: command body; 'mhbp --help' stays fast
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self.progress = Progress(TextColumn("[bold]{task.description:<14}"), BarColumn(), MofNCompleteColumn(),
                                     TextColumn("frames"), TimeElapsedColumn(), transient=True)

    def __enter__(self) -> FrameBars:
        if self.progress is not None:
            self.progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.progress is not None:
            self.progress.__exit__(*exc)

    def start_resim(self, clock: Any) -> None:
        if self.progress is not None:
            self._resim = self.progress.add_task("re-simulating", total=clock.count)

    def resim_frame(self, k: int, t_ns: int, qpos: Any) -> None:
        if self._resim is not None:
            self.progress.update(self._resim, completed=k + 1)

    def start_render(self, frames: int) -> None:
        if self.progress is not None:
            self._render = self.progress.add_task("rendering", total=frames)

    def render_frame(self, k: int) -> None:
        if self._render is not None:
            self.progress.update(self._render, completed=k + 1)
