"""The fast path of ``tests/harness.run``: the real ``mhbp`` entry point in a child process.

Starting ``.venv/bin/mhbp`` costs seconds of imports on a loaded machine, too slow for dozens of
fault cases. So a small server process imports ``mhbp.cli`` once and, for every command, forks a
child that does exactly what the console script does (``sys.argv = ["mhbp", …]``;
``sys.exit(main())``) with its own working directory, environment, stdin from /dev/null and
stdout/stderr going to files. An exception that escapes ``main`` reaches the child
interpreter's top level, which prints the traceback and exits 1, as the console script would;
the interpreter shuts down normally, so shutdown noise lands on stderr too.
``tests/faults/test_faults_entry.py`` checks that this gives the same result as ``.venv/bin/mhbp``.

Run as a script, this module is the server (one JSON request per stdin line). Tests use
``tests/harness.py``, not this module.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path


class ForkServer:
    """The client side: one server process; :meth:`run` one command at a time."""

    def __init__(self, env: dict[str, str]) -> None:
        self._proc = subprocess.Popen(
            [sys.executable, __file__], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env,
        )
        ready = self._read_line(120.0)
        assert ready.get("ready"), ready
        root = Path(__file__).resolve().parent.parent
        strays = {name: f for name, f in ready["files"].items()
                  if not Path(f).resolve().is_relative_to(root) or Path(f).resolve().relative_to(root).parts[0] == "tests"}
        assert not strays, f"the fork server imports code from outside this checkout ({root}): {strays}"
        self._tmp = Path(tempfile.mkdtemp(prefix="mhbp-fork-io-"))
        self._n = 0

    def run(self, argv: list[str], *, cwd: Path | None, env: dict[str, str], timeout: float) -> tuple[int, str, str]:
        """``mhbp ARGV…`` in a forked child: (exit code, stdout, stderr); killed after ``timeout`` s."""
        self._n += 1
        out, err = self._tmp / f"{self._n}.out", self._tmp / f"{self._n}.err"
        request = {"argv": argv, "cwd": str(cwd or self._tmp), "env": env, "out": str(out), "err": str(err)}
        assert self._proc.stdin is not None
        self._proc.stdin.write(json.dumps(request) + "\n")
        self._proc.stdin.flush()
        pid = self._read_line(30.0)["pid"]
        try:
            code = self._read_line(timeout)["code"]
        except BaseException:  # our deadline or the test's (pytest-timeout): end the child, keep the protocol in step
            os.kill(pid, signal.SIGKILL)
            self._read_line(30.0)
            raise
        result = (code, out.read_text(errors="replace"), err.read_text(errors="replace"))
        out.unlink()
        err.unlink()
        return result

    def _read_line(self, timeout: float) -> dict:
        assert self._proc.stdout is not None
        ready, _, _ = select.select([self._proc.stdout], [], [], timeout)
        if not ready:
            raise TimeoutError(f"mhbp did not finish within {timeout} s")
        line = self._proc.stdout.readline()
        if not line:
            raise RuntimeError("the mhbp fork server died")
        return json.loads(line)

    def close(self) -> None:
        if self._proc.stdin is not None:
            self._proc.stdin.close()
        self._proc.wait(timeout=30)
        shutil.rmtree(self._tmp, ignore_errors=True)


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
    files = {name: sys.modules[name].__file__ for name in ("mhbp", "recorders", "projections", "projections.project")}
    print(json.dumps({"ready": True, "files": files}), flush=True)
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
    # Run as a script, this file's folder (tests/) is sys.path[0], and tests/projections would
    # shadow the top-level projections package (its submodules then came from the editable
    # install, another checkout's code): put the repository root there instead.
    sys.path[0] = str(Path(__file__).resolve().parent.parent)
    _serve()
