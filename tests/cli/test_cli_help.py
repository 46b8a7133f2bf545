"""Every command and group of ``mhbp`` has working ``--help`` with a description.

The commands are discovered from the registered app, so commands added later are covered too.
"""

from __future__ import annotations

import re
from typing import Any

import pytest
import typer.main

from mhbp.cli.app import app
from tests.harness import invoke


def _walk(command: Any, path: tuple[str, ...]) -> list[tuple[tuple[str, ...], Any]]:
    """``(path, command)`` for a Click command and, recursively, every subcommand of a group."""
    found = [(path, command)]
    subcommands = getattr(command, "commands", None) or {}  # a group (Typer bundles its own Click)
    for name in sorted(subcommands):
        found.extend(_walk(subcommands[name], (*path, name)))
    return found


COMMANDS = _walk(typer.main.get_command(app), ())


def _flat(text: str) -> str:
    """Help text without Rich's box characters and line wrapping."""
    return " ".join(re.sub(r"[│╭╮╰╯─]", " ", text).split())


def test_the_app_has_the_db_group_and_its_commands() -> None:
    paths = {path for path, _ in COMMANDS}
    assert {("db",), ("db", "start"), ("db", "stop"), ("db", "status"), ("db", "reset")} <= paths


@pytest.mark.parametrize("path,command", COMMANDS, ids=[" ".join(p) or "mhbp" for p, _ in COMMANDS])
def test_help(path: tuple[str, ...], command: Any) -> None:
    result = invoke(*path, "--help")
    assert result.code == 0, result.output
    out = _flat(result.output)
    assert f"Usage: mhbp {' '.join(path)}".rstrip() in out
    description = (command.help or command.short_help or "").strip()
    assert description, f"'mhbp {' '.join(path)}' has no description"
    first_words = " ".join(_flat(description).split()[:4])
    assert first_words in out
