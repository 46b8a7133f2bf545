"""Every command reports an :class:`MhbpError` the same way, through one decorator
(``one_line_errors`` of the CLI's private ``_errors`` module, which marks what it wraps): one line
``error: …`` on stderr and the error's exit code, under ``CliRunner`` as under the console script."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import typer

from mhbp.cli.app import app
from mhbp.errors import LogError, TutorError
from tests.harness import console, invoke

WRAPPED = "__mhbp_one_line_errors__"
"""The mark the decorator leaves on a command."""


def _callbacks(group: typer.Typer, path: tuple[str, ...] = ()) -> Iterator[tuple[str, Callable[..., Any]]]:
    for info in group.registered_commands:
        name = info.name or info.callback.__name__
        yield " ".join((*path, name)), info.callback
    for info in group.registered_groups:
        sub = info.typer_instance
        name = info.name or sub.info.name
        if sub.registered_callback is not None and sub.registered_callback.callback is not None:
            yield " ".join((*path, name)) + " (group)", sub.registered_callback.callback
        yield from _callbacks(sub, (*path, name))


CALLBACKS = sorted(_callbacks(app))


def test_every_command_reports_errors_through_the_one_decorator() -> None:
    names = [name for name, _ in CALLBACKS]
    assert {"record", "tutor reward", "project", "graph drop", "replay", "ship-logs", "log info"} <= set(names)
    bare = [name for name, fn in CALLBACKS if not getattr(fn, WRAPPED, False)]
    assert not bare, f"commands without @one_line_errors: {bare}"


@pytest.mark.parametrize("args", [["log", "info", "{missing}"], ["decisions", "{missing}"], ["replay", "{missing}"]])
def test_a_missing_log_is_one_line_and_exit_code_2(tmp_path: Path, args: list[str]) -> None:
    missing = str(tmp_path / "none.mcap")
    result = invoke(*[a.format(missing=missing) for a in args])
    assert result.code == LogError.exit_code == 2
    assert result.out == "" and "none.mcap" in result.one_error_line()


def test_the_console_script_prints_the_same_line(tmp_path: Path) -> None:
    missing = tmp_path / "none.mcap"
    done = console("log", "info", missing)
    in_process = invoke("log", "info", missing)
    assert done.code == in_process.code == 2
    assert done.err == in_process.err and done.one_error_line() == in_process.one_error_line()
    assert done.out == ""


def test_the_message_keeps_its_hint() -> None:
    result = invoke("tutor", "reward", "lots")
    assert result.code == TutorError.exit_code
    assert result.one_error_line() == "error: reward 'lots' is not a number (e.g. 'mhbp tutor reward +10')"
