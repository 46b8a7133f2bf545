"""``tests/harness.py`` is the one way tests drive the CLI and wait: its strengths agree, a wait on a
child that ends first fails at once and says why, and no test module reaches the CLI another way
or sleeps."""

from __future__ import annotations

import ast
import json
import re
import socket
from pathlib import Path

import pytest

from tests import harness

TESTS = Path(__file__).resolve().parent
OWNERS = {"harness.py", "forkserver.py"}


def test_in_process_and_child_show_the_same_error(tmp_path: Path) -> None:
    missing = tmp_path / "missing.mcap"
    here, child = harness.invoke("log", "info", missing), harness.run("log", "info", missing)
    assert here.code == child.code == 2 and here.exception is None
    assert here.err == child.err and child.one_error_line() == f"error: {missing}: no such log file"
    assert here.out == child.out == ""


def test_a_wait_on_a_child_that_ends_first_fails_with_its_stderr(tmp_path: Path) -> None:
    with harness.spawn("log", "info", tmp_path / "missing.mcap") as child:
        with pytest.raises(pytest.fail.Exception, match=r"ended \(2\) before a file that never comes"):
            child.wait_for((tmp_path / "never").exists, "a file that never comes")
        assert "no such log file" in child.finish().err


def test_a_child_past_its_deadline_is_killed_and_the_next_command_runs(tmp_path: Path) -> None:
    announce = tmp_path / "mhbp" / "tutor" / "current.json"
    announce.parent.mkdir(parents=True)
    with socket.socket() as silent:  # connections wait in its backlog; nobody ever answers
        silent.bind(("127.0.0.1", 0))
        silent.listen(1)
        announce.write_text(json.dumps({"run_id": "silent", "host": "127.0.0.1", "port": silent.getsockname()[1], "token": "t"}))
        with pytest.raises(TimeoutError, match="did not finish within 0.5 s"):
            harness.run("tutor", "reward", "1", env={"XDG_DATA_HOME": str(tmp_path)}, timeout=0.5)
    assert harness.run("--version").code == 0, "the fork server is in step for the next command"


def test_a_simulating_command_needs_the_mujoco_marker(request: pytest.FixtureRequest) -> None:
    assert request.node.get_closest_marker("mujoco") is None
    with pytest.raises(pytest.fail.Exception, match="runs 'mhbp record' \\(MuJoCo\\) without the mujoco marker"):
        harness._needs_mujoco_marker(["record", "baseline"], ran=True)
    harness._needs_mujoco_marker(["record", "--seed", "abc"], ran=False)  # refused before it simulated
    harness._needs_mujoco_marker(["body", "--help"], ran=True)
    harness._needs_mujoco_marker(["log", "info", "x.mcap"], ran=True)


def _cli_bypasses(path: Path) -> list[str]:
    """Imports of Typer's test runner, subprocess calls that name the console script, and sleeps, in one module."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Call) and ast.unparse(node.func) in ("time.sleep", "sleep"):
            found.append(f"{path.name}:{node.lineno}: sleeps (wait on a condition: harness.wait_until or Child.wait_for)")
        if isinstance(node, ast.ImportFrom) and node.module == "typer.testing":
            found.append(f"{path.name}:{node.lineno}: imports typer.testing")
        if isinstance(node, ast.Call) and ast.unparse(node.func).startswith("subprocess."):
            text = ast.unparse(node)
            if re.search(r"\bmhbp\b(?!\.)|CONSOLE_SCRIPT|cli\.app", text, re.IGNORECASE):
                found.append(f"{path.name}:{node.lineno}: runs the CLI through subprocess")
    return found


def test_the_bypass_check_sees_each_way_around(tmp_path: Path) -> None:
    sample = tmp_path / "sample.py"
    sample.write_text(
        "import subprocess, sys\nfrom typer.testing import CliRunner\nMHBP = ['mhbp']\n"
        "subprocess.run([*MHBP, 'log'])\nsubprocess.run([sys.executable, '-c', 'from mhbp.cli.app import main'])\n"
        "subprocess.run([sys.executable, '-c', 'from mhbp.replay.run import scratch_run_id'])\nimport time\ntime.sleep(1)\n"
    )
    assert [hit.split(": ", 1)[0] for hit in _cli_bypasses(sample)] == ["sample.py:2", "sample.py:4", "sample.py:5", "sample.py:8"]


def test_wait_until_returns_once_true_and_fails_after_its_deadline(tmp_path: Path) -> None:
    calls: list[int] = []
    harness.wait_until(lambda: calls.append(1) or len(calls) >= 3, "third call", poll=0)
    assert len(calls) == 3
    with pytest.raises(pytest.fail.Exception, match="no file that never comes after 0.1 s"):
        harness.wait_until((tmp_path / "never").exists, "file that never comes", timeout=0.1)


def test_no_test_drives_the_cli_around_the_harness() -> None:
    modules = [p for p in TESTS.rglob("*.py") if p.name not in OWNERS]
    assert len(modules) > 40
    hits = [hit for p in modules for hit in _cli_bypasses(p)]
    assert not hits, "drive the CLI and wait with tests/harness.py (invoke, run, console, spawn, wait_until):\n" + "\n".join(hits)
