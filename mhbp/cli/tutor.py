"""``mhbp tutor``: be the human tutor of a running recording (send rewards and penalties)."""

from __future__ import annotations

import math

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import TutorError

tutor_app = typer.Typer(
    help=(
        "Be the human tutor of a running recording (one started with 'mhbp record … --tutor human'). "
        "The recording listens on 127.0.0.1 and logs what you send at its current simulation time."
    ),
    no_args_is_help=True,
)


def register(app: typer.Typer) -> None:
    """Add the ``tutor`` group to the root app."""
    app.add_typer(tutor_app, name="tutor")


# a negative VALUE ("-10") is the argument, not an unknown short option
_NUMBERS = {"ignore_unknown_options": True}


@tutor_app.command("reward", context_settings=_NUMBERS)
@one_line_errors
def tutor_reward(
    value: str = typer.Argument(..., metavar="VALUE", help="The reward, e.g. +10, 1.5 or -10 (a penalty; 'mhbp tutor penalty 10' says the same)."),
    note: str = typer.Option("", "--note", help="A short note stored with the Reward node (at most 200 characters)."),
    run: str = typer.Option(None, "--run", metavar="RUN_ID", help="The recording to tutor, when several listen (by run id; default: the only one)."),
) -> None:
    """Send a reward to the running recording; it is logged at the recording's current simulation time.
    If it does not answer in time the same message is sent again, and it is applied once."""
    _send(_number(value), note, run)


@tutor_app.command("penalty", context_settings=_NUMBERS)
@one_line_errors
def tutor_penalty(
    value: str = typer.Argument(..., metavar="VALUE", help="Size of the penalty, e.g. 10 (sent as -10)."),
    note: str = typer.Option("", "--note", help="A short note stored with the Reward node (at most 200 characters)."),
    run: str = typer.Option(None, "--run", metavar="RUN_ID", help="The recording to tutor, when several listen (by run id; default: the only one)."),
) -> None:
    """Send a penalty (a negative reward) to the running recording."""
    _send(-abs(_number(value)), note, run)


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise TutorError(f"reward {text!r} is not a number", hint="e.g. 'mhbp tutor reward +10'") from None
    if not math.isfinite(value):
        raise TutorError(f"reward {text!r} must be a finite number")
    return value


def _send(value: float, note: str, run: str | None) -> None:
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.run.tutor_client import send_reward

    answer = send_reward(value, note, run=run, warn=lambda text: typer.echo(text, err=True))
    typer.echo(f"sent {value:+g} to run {answer.get('run_id')}")
