"""One way for tests to drive the ``mhbp`` command line, in four strengths:

* :func:`invoke` — in process through Typer's ``CliRunner`` (fast; the exception that escaped is
  kept). For output, exit codes and errors of a command.
* :func:`run` — the real entry point in a child process (a fork of a warm server, see
  ``tests/forkserver.py``), for what only a process shows: its exit code and streams as a user sees
  them, its own environment and working folder.
* :func:`spawn` — the console script ``.venv/bin/mhbp`` running in the background, for signals and
  for talking to a running recording; :meth:`Child.wait_for` waits on what it does (a file, a log
  event, a socket), never a fixed time. :func:`console` runs the console script to the end, for
  what needs a fresh interpreter (variables read at import, e.g. ``MUJOCO_GL``). :func:`wait_until`
  is the same bounded wait for a condition with no child behind it.

Child processes get :func:`base_env` — Neo4j pointed at a closed port and a private
``XDG_DATA_HOME`` — plus the ``env`` given, so none reaches a server or a tutor file by accident;
pass the ``neo4j_env`` fixture to let one use the test server.
"""

from __future__ import annotations

import atexit
import functools
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests import markers

CONSOLE_SCRIPT = Path(sys.executable).with_name("mhbp")
SIMULATING = frozenset({"record", "replay", "body", "ship-logs", "sweep", "benchmark"})
"""Commands that load the MuJoCo body when they run: a test that runs one carries ``mujoco``."""
TIMEOUT_S = 120.0
"""Default bound on one command or one wait (the per-test timeout is the same)."""


@dataclass(frozen=True)
class Result:
    """What a user sees: the exit code and the streams (``output``: both, as a terminal shows them)."""

    code: int
    out: str
    err: str
    output: str
    exception: BaseException | None = None
    """In process only: the exception that ended the command (``SystemExit`` excluded)."""

    @property
    def err_lines(self) -> list[str]:
        return [line for line in self.err.splitlines() if line.strip()]

    def one_error_line(self) -> str:
        """The single ``error: …`` line on stderr; fails the test if there is anything else."""
        assert self.code != 0, f"exit 0 on a fault:\nstdout: {self.out}\nstderr: {self.err}"
        assert "Traceback" not in self.err and "Traceback" not in self.out, self.err
        assert len(self.err_lines) == 1, f"expected one line on stderr, got:\n{self.err}"
        line = self.err_lines[0]
        assert line.startswith("error: "), line
        return line


def _needs_mujoco_marker(args: tuple[object, ...] | list[str], ran: bool) -> None:
    """Fail the current test if it ran a simulating command without the ``mujoco`` marker (``tests/markers.py``)."""
    words = [str(a) for a in args]
    if not (ran and words and words[0] in SIMULATING and "--help" not in words):
        return
    item = markers.current_test()
    if item is not None and item.get_closest_marker("mujoco") is None:
        pytest.fail(f"{item.nodeid} runs 'mhbp {words[0]}' (MuJoCo) without the mujoco marker: mark it (see tests/markers.py)",
                    pytrace=False)


def invoke(*args: object, app: object | None = None, env: dict[str, str] | None = None, input: str | None = None) -> Result:
    """``mhbp ARGS…`` in this process (``app``: another Typer root, e.g. one holding a single group)."""
    from typer.testing import CliRunner  # deferred: tests that only run children never load Typer's runner

    if app is None:
        from mhbp.cli.app import app  # deferred: the whole CLI, only when the default app is asked for
    done = CliRunner().invoke(app, [str(a) for a in args], env=env, input=input)
    exception = None if isinstance(done.exception, SystemExit) else done.exception
    _needs_mujoco_marker(args, done.exit_code == 0)
    return Result(done.exit_code, done.stdout, done.stderr, done.output, exception)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (bound once, then released)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


DEAD_NEO4J_URI = f"bolt://127.0.0.1:{free_port()}"
"""A Bolt address where no Neo4j answers: the default for children, so none reaches or starts a server by accident."""


@functools.cache
def _private_home() -> Path:
    home = Path(tempfile.mkdtemp(prefix="mhbp-test-home-"))
    atexit.register(shutil.rmtree, home, ignore_errors=True)
    return home


def base_env() -> dict[str, str]:
    """This process's environment with Neo4j pointed nowhere and a private ``XDG_DATA_HOME``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NEO4J_")}
    env.update(NEO4J_URI=DEAD_NEO4J_URI, XDG_DATA_HOME=str(_private_home()), COLUMNS="120", _TYPER_FORCE_DISABLE_TERMINAL="1")
    return env


def neo4j_env(settings: object) -> dict[str, str]:
    """Variables that point a child at the server of ``settings`` (a ``Neo4jSettings``; the ``neo4j_env`` fixture)."""
    return {
        "NEO4J_URI": settings.uri, "NEO4J_USERNAME": settings.username,  # type: ignore[attr-defined]
        "NEO4J_PASSWORD": settings.password, "NEO4J_DATABASE": settings.database,  # type: ignore[attr-defined]
    }


@functools.cache
def _fork_server():  # noqa: ANN202
    from tests.forkserver import ForkServer  # deferred: the server script, only when a child is run

    server = ForkServer(base_env())
    atexit.register(server.close)
    return server


def run(*args: object, env: dict[str, str] | None = None, cwd: Path | None = None, timeout: float = TIMEOUT_S) -> Result:
    """``mhbp ARGS…`` as a child process (forked from a warm server; the same result as the console script)."""
    code, out, err = _fork_server().run([str(a) for a in args], cwd=cwd, env={**base_env(), **(env or {})}, timeout=timeout)
    _needs_mujoco_marker(args, code == 0)
    return Result(code, out, err, out + err)


def console(*args: object, env: dict[str, str] | None = None, cwd: Path | None = None, timeout: float = TIMEOUT_S,
            script: Path = CONSOLE_SCRIPT) -> Result:
    """``.venv/bin/mhbp ARGS…`` to the end in a fresh interpreter (slow: seconds of imports); ``script``
    names another installation's console script (e.g. a wheel installed into a fresh venv)."""
    done = subprocess.run([str(script), *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          env={**base_env(), **(env or {})}, stdin=subprocess.DEVNULL, timeout=timeout)
    _needs_mujoco_marker(args, done.returncode == 0)
    return Result(done.returncode, done.stdout, done.stderr, done.stdout + done.stderr)


def wait_until(ready: Callable[[], object], what: str, timeout: float = TIMEOUT_S, poll: float = 0.02) -> None:
    """Until ``ready()`` is true (a file appears, a queue fills…), checked every ``poll`` s; fails after ``timeout`` s.

    The one polling loop of the tests: a bounded wait on a condition, never a fixed sleep.
    """
    deadline = time.monotonic() + timeout
    while not ready():
        if time.monotonic() > deadline:
            pytest.fail(f"no {what} after {timeout} s")
        time.sleep(poll)


class Child:
    """A running ``.venv/bin/mhbp`` (from :func:`spawn`); a context manager that kills it if still running."""

    def __init__(self, args: list[str], env: dict[str, str], cwd: Path | None) -> None:
        self.args = args
        self.proc = subprocess.Popen([str(CONSOLE_SCRIPT), *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.result: Result | None = None

    def wait_for(self, ready: Callable[[], object], what: str, timeout: float = TIMEOUT_S) -> None:
        """Until ``ready()`` is true (a file appears, an event is in the log…); fails if the child ends first or after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while not ready():
            if time.monotonic() > deadline:
                self.kill()
                pytest.fail(f"mhbp {' '.join(self.args)}: no {what} after {timeout} s")
            try:
                self.proc.wait(timeout=0.05)  # wakes at once if the child ends
            except subprocess.TimeoutExpired:
                continue
            if not ready():
                done = self.finish()
                pytest.fail(f"mhbp {' '.join(self.args)} ended ({done.code}) before {what}:\n{done.err}")

    def interrupt(self) -> None:
        """Ctrl-C."""
        self.proc.send_signal(signal.SIGINT)

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()

    def finish(self, timeout: float = TIMEOUT_S) -> Result:
        """Wait for the child to end (killed after ``timeout`` s); its exit code and streams."""
        if self.result is None:
            try:
                out, err = self.proc.communicate(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.kill()
                out, err = self.proc.communicate()
            self.result = Result(self.proc.returncode, out, err, out + err)
        return self.result

    def __enter__(self) -> Child:
        return self

    def __exit__(self, *exc: object) -> None:
        self.kill()
        self.finish()


def spawn(*args: object, env: dict[str, str] | None = None, cwd: Path | None = None) -> Child:
    """Start ``.venv/bin/mhbp ARGS…`` in the background (use it as a context manager)."""
    _needs_mujoco_marker(args, True)
    return Child([str(a) for a in args], {**base_env(), **(env or {})}, cwd)
