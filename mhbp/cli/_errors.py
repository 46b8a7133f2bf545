"""How every ``mhbp`` command reports a problem: an :class:`~mhbp.errors.MhbpError` becomes one
line ``error: <what and where> (<fix>)`` on stderr and the error's exit code.

Each command is wrapped by :func:`one_line_errors` where it is defined, so the behaviour is the
same whichever Typer app calls it (``mhbp`` itself, or a test's ``CliRunner``); the console entry
point :func:`mhbp.cli.app.main` uses :func:`report` for anything raised outside a command.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import ParamSpec, TypeVar

import typer

from mhbp.errors import MhbpError

P = ParamSpec("P")
R = TypeVar("R")
WRAPPED = "__mhbp_one_line_errors__"
"""Attribute set on a wrapped command (``tests/cli`` checks every command has it)."""


def report(exc: MhbpError) -> int:
    """Print ``exc`` as one line on stderr; returns the exit code to leave with."""
    typer.echo(f"error: {exc}", err=True)
    return exc.exit_code


def one_line_errors(command: Callable[P, R]) -> Callable[P, R]:
    """``command`` with any :class:`MhbpError` it raises turned into :func:`report` and an exit."""

    @functools.wraps(command)
    def run(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            return command(*args, **kwargs)
        except MhbpError as exc:
            raise typer.Exit(code=report(exc)) from None

    setattr(run, WRAPPED, True)
    return run
