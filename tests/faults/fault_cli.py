"""Run the real ``mhbp`` console entry point as a separate process, fast.

Starting ``.venv/bin/mhbp`` costs seconds of imports on a loaded machine, too slow for dozens of
fault cases. So a small server process imports ``mhbp.cli`` once and, for every command, forks a
child that does exactly what the console script does (``sys.argv = ["mhbp", …]``;
``sys.exit(main())``) with its own working directory, environment, stdin from /dev/null and
stdout/stderr going to files. An exception that escapes ``main`` reaches the child
interpreter's top level, which prints the traceback and exits 1, as the console script would;
the interpreter shuts down normally, so shutdown noise lands on stderr too.
``tests/faults/test_faults_entry.py`` checks that this gives the same result as ``.venv/bin/mhbp``.

Run as a script, this module is the server (one JSON request per stdin line).
"""

from __future__ import annotations

import atexit
import functools
import json
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

CONSOLE_SCRIPT = Path(sys.executable).with_name("mhbp")
TIMEOUT_S = 180.0


@dataclass(frozen=True)
class Result:
    """What a user sees: the exit code, stdout and stderr."""

    code: int
    out: str
    err: str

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


class MhbpRunner:
    """Runs ``mhbp ARGS…`` through the fork server (see the module docstring)."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = dict(env)
        self._proc = subprocess.Popen(
            [sys.executable, __file__], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=self.env,
        )
        ready = self._read_line()
        assert ready.get("ready"), ready
        self._tmp = Path(tempfile.mkdtemp(prefix="mhbp-fault-io-"))
        self._n = 0

    def __call__(self, *args: object, cwd: Path | None = None, env: dict[str, str] | None = None) -> Result:
        self._n += 1
        out, err = self._tmp / f"{self._n}.out", self._tmp / f"{self._n}.err"
        request = {
            "argv": [str(a) for a in args],
            "cwd": str(cwd or self._tmp),
            "env": {**self.env, **(env or {})},
            "out": str(out),
            "err": str(err),
        }
        assert self._proc.stdin is not None
        self._proc.stdin.write(json.dumps(request) + "\n")
        self._proc.stdin.flush()
        pid = self._read_line()["pid"]
        try:
            code = self._read_line()["code"]
        except TimeoutError:
            os.kill(pid, signal.SIGKILL)
            raise
        result = Result(code, out.read_text(errors="replace"), err.read_text(errors="replace"))
        out.unlink()
        err.unlink()
        return result

    def _read_line(self) -> dict:
        assert self._proc.stdout is not None
        ready, _, _ = select.select([self._proc.stdout], [], [], TIMEOUT_S)
        if not ready:
            raise TimeoutError(f"mhbp did not finish within {TIMEOUT_S} s")
        line = self._proc.stdout.readline()
        if not line:
            raise RuntimeError("the mhbp fork server died")
        return json.loads(line)

    def close(self) -> None:
        if self._proc.stdin is not None:
            self._proc.stdin.close()
        self._proc.wait(timeout=30)
        shutil.rmtree(self._tmp, ignore_errors=True)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (bound once, then released)."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


DEAD_NEO4J_URI = f"bolt://127.0.0.1:{free_port()}"
"""A Bolt address where no Neo4j answers: the default, so no command reaches or starts a server by accident."""


def base_env() -> dict[str, str]:
    """The test process's environment with Neo4j pointed nowhere and a private ``XDG_DATA_HOME``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NEO4J_")}
    home = Path(tempfile.mkdtemp(prefix="mhbp-fault-home-"))
    atexit.register(shutil.rmtree, home, ignore_errors=True)
    env.update(NEO4J_URI=DEAD_NEO4J_URI, XDG_DATA_HOME=str(home), COLUMNS="120")
    return env


def neo4j_env(settings: object) -> dict[str, str]:
    """Environment variables that point ``mhbp`` at the server of ``settings`` (a ``Neo4jSettings``)."""
    return {
        "NEO4J_URI": settings.uri, "NEO4J_USERNAME": settings.username,  # type: ignore[attr-defined]
        "NEO4J_PASSWORD": settings.password, "NEO4J_DATABASE": settings.database,  # type: ignore[attr-defined]
    }


@functools.cache
def shared_runner() -> MhbpRunner:
    """One fork server for the whole test session (closed at exit)."""
    runner = MhbpRunner(base_env())
    atexit.register(runner.close)
    return runner


def run_console_script(*args: object, env: dict[str, str], cwd: Path) -> Result:
    """``.venv/bin/mhbp ARGS…`` as a plain subprocess (slow; for the equivalence check)."""
    proc = subprocess.run([str(CONSOLE_SCRIPT), *map(str, args)], capture_output=True, text=True, env=env, cwd=cwd,
                          stdin=subprocess.DEVNULL, timeout=TIMEOUT_S)
    return Result(proc.returncode, proc.stdout, proc.stderr)


# ---------------------------------------------------------------------- the server


def _child(request: dict) -> None:
    """Become ``mhbp ARGV…``; never returns (SystemExit or an exception ends the process)."""
    devnull = os.open(os.devnull, os.O_RDONLY)
    os.dup2(devnull, 0)
    for fd, name in ((1, "out"), (2, "err")):
        target = os.open(request[name], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.dup2(target, fd)
        os.close(target)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    sys.stdin = open(0, closefd=False)  # noqa: SIM115 - the child's stdin is /dev/null
    sys.argv = ["mhbp", *request["argv"]]
    from mhbp.cli.app import main

    sys.exit(main())


PRELOAD = (
    "mhbp.cli.app", "recorders.reader", "recorders.writer", "recorders.recovery", "projections.project",
    "projections.graph", "projections.tables", "mhbp.report.decision_log", "mhbp.replay.run", "mhbp.run.record",
    "mhbp.body", "mhbp.body.controller", "mhbp.run.agent", "mhbp.run.tutor", "mhbp.report.write", "recorders.versions",
    "typer._adapters",  # Typer imports pydantic on every invocation
)
"""Modules the commands import lazily; imported once here so each child starts warm (import cost only)."""


def _serve() -> None:
    import gc
    import importlib

    for name in PRELOAD:
        importlib.import_module(name)
    gc.freeze()  # children then do not copy the parent's heap when they collect or shut down
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        request = json.loads(line)
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _child(request)  # exceptions propagate to this interpreter's top level, as in the console script
        print(json.dumps({"pid": pid}), flush=True)
        _, status = os.waitpid(pid, 0)
        print(json.dumps({"code": os.waitstatus_to_exitcode(status)}), flush=True)


if __name__ == "__main__":
    _serve()
