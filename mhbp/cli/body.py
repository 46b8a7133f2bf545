"""``mhbp body …``: look at a body (motors, sensors, a picture) and at macro-action files."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors

body_app = typer.Typer(
    help=(
        "The simulated body (MuJoCo MJCF) and its micro-actions. The default body is 'atlas', "
        "an Atlas-like humanoid with 26 position-controlled joints; --body takes any MJCF file."
    ),
    no_args_is_help=True,
)

_BODY = typer.Option("atlas", "--body", "-b", help="'atlas' (the shipped Atlas humanoid) or the path of an MJCF .xml file.")


@body_app.command("info")
@one_line_errors
def info(body: str = _BODY) -> None:
    """List the body's motors (joint name, range in radians, default, how it is driven), actuators, sensors and sites."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.body import load_body
    from mhbp.body.perception import channels

    b = load_body(body)
    lines = [f"body {b.name}  {b.path}", f"sha256 {b.sha256}",
             f"mass {float(b.model.body_subtreemass[0]):.1f} kg  timestep {b.model.opt.timestep:g} s (the run config overrides it)",
             f"joints ({len(b.joints)} motors):"]
    lines += [f"  {j.name:<20} {j.kind:<6} [{j.range[0]:+.3f}, {j.range[1]:+.3f}]  default {j.default:+.3f}  "
              f"drive {j.drive} via {j.actuator}" for j in b.joints]
    if b.other_joints:
        lines.append(f"other joints (not driven): {', '.join(b.other_joints)}")
    lines.append(f"actuators ({len(b.actuators)}):")
    lines += [f"  {a.name:<20} {a.kind:<8} on {a.target}" for a in b.actuators]
    lines.append(f"sensors ({len(b.sensors)}), read with function_0003:")
    for s in b.sensors.values():
        names = channels(s)
        shown = ", ".join(names) if len(names) <= 4 else f"{names[0]} … {names[-1]}"
        lines.append(f"  {s.name:<20} {s.kind:<14} {s.dim} value(s): {shown}")
    lines.append(f"sites: {', '.join(b.sites) or 'none'}")
    typer.echo("\n".join(lines))


@body_app.command("render")
@one_line_errors
def render(
    output: Path = typer.Option(..., "--output", "-o", help="PNG file to write."),
    body: str = _BODY,
    seconds: float = typer.Option(0.0, "--seconds", "-s", help="Simulated seconds to run before the picture is taken (after --macro, if given)."),
    camera: str = typer.Option("", "--camera", help="A camera of the model (e.g. LeftEye); default: an outside view."),
    width: int = typer.Option(640, "--width", help="Picture width in pixels."),
    height: int = typer.Option(480, "--height", help="Picture height in pixels."),
    macro: Path = typer.Option(None, "--macro", "-m", help="Run this macro-action (fig. 15 JSON) first, e.g. to raise an arm."),
    seed: int = typer.Option(0, "--seed", help="Seed for the macro-action's random parameters."),
) -> None:
    """Write a picture of the body, rendered offscreen (needs OSMesa or EGL; set MUJOCO_GL=osmesa or egl).

    Example: mhbp body render --macro raise_arm.json --seconds 1 -o pose.png
    """
    # deferred: command body; 'mhbp --help' stays fast
    import numpy as np

    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.body import Controller, load_body
    from mhbp.actions.macro import load_calls
    from mhbp.body.render import OffscreenRenderer, overview_camera, write_png
    from mhbp.config.model import RunConfig
    from mhbp.errors import BodyError
    from mhbp.ids import IdCounter

    if width < 16 or height < 16:
        raise BodyError(f"picture size {width}x{height} is too small", hint="use at least 16x16 pixels")
    calls = load_calls(macro) if macro is not None else ()
    b = load_body(body)
    controller = Controller(b, RunConfig())
    controller.validate(calls)
    rng, ids = np.random.default_rng(seed), IdCounter()
    for index, call in enumerate(calls):
        controller.execute(1, index, call, rng, ids)
    controller.advance(seconds)
    # deferred: command body; 'mhbp --help' stays fast
    import mujoco

    mujoco.mj_forward(b.model, b.data)
    with OffscreenRenderer(b.model, width, height) as renderer:
        rgb = renderer.render(b.data, camera or overview_camera(b.model, b.data))
    controller.close()
    write_png(output, rgb)
    typer.echo(f"wrote {output} ({width}x{height}, body {b.name} at t={controller.time_ns / 1e9:g} s)")


@body_app.command("source")
@one_line_errors
def source(file: Path = typer.Argument(..., help="A macro-action in the JSON form of thesis fig. 15.")) -> None:
    """Print a macro-action JSON file in the Python-source form of thesis fig. 16 (for reading; never executed)."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.actions.macro import direction_of, load_calls
    from mhbp.actions.source import render_source

    calls = load_calls(file)
    typer.echo(f"# {len(calls)} call(s), direction {direction_of(calls)}")
    typer.echo(render_source(calls), nl=False)


def register(app: typer.Typer) -> None:
    """Add the ``body`` command group to the root app."""
    app.add_typer(body_app, name="body")
