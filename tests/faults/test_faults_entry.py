"""``tests/harness.run`` (the fork server of ``tests/forkserver.py``) behaves like ``.venv/bin/mhbp``: the same exit code,
stdout and stderr for a fault, and an exception that escapes ``main`` is a traceback and exit 1
(so the fault tests would see one)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.harness import console, run


def test_same_result_as_the_console_script(tmp_path: Path) -> None:
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"\x89MCAP0\r\n" + b"not really" * 10)
    args = ("log", "cat", garbage)
    forked = run(*args, cwd=tmp_path)
    real = console(*args, cwd=tmp_path)
    assert (forked.code, forked.out, forked.err) == (real.code, real.out, real.err)
    assert real.code == 2 and real.err.startswith(f"error: {garbage}, byte ") and real.err.count("\n") == 1


def test_an_escaping_exception_is_a_traceback_and_exit_1(tmp_path: Path) -> None:
    """An exception that escapes in the child reaches its interpreter's top level, as one escaping
    ``main`` would in the console script (here: the child cannot enter a working folder that is gone)."""
    gone = tmp_path / "gone"
    result = run("--version", cwd=gone)
    assert result.code == 1
    assert result.err.startswith("Traceback (most recent call last):") and "FileNotFoundError" in result.err
    assert run("--version").code == 0, "the server keeps serving"


def test_usage_errors_are_one_line_naming_the_command() -> None:
    """A bad option value or an unknown command: one line, the command, and where the help is."""
    for args, command, needle in (
        (["record", "--seed", "abc", "baseline"], "mhbp record", "'--seed'"),
        (["decisions", "--cycles", "0", "x.mcap"], "mhbp decisions", "'--cycles'"),
        (["bogus"], "mhbp", "No such command 'bogus'"),
    ):
        line = run(*args).one_error_line()
        assert line.startswith(f"error: {command}: ") and needle in line and f"(see '{command} --help')" in line
