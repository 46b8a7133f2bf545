"""Process and socket helpers for the local Neo4j server (Linux ``/proc`` based)."""

from __future__ import annotations

import errno
import os
import re
import signal
import socket
import time
from pathlib import Path

ENTRY_POINT = "org.neo4j.server.CommunityEntryPoint"


def port_in_use(port: int, host: str = "127.0.0.1") -> bool:
    """True when something already listens on (or holds) ``host:port``."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds: TIME_WAIT is fine
        try:
            probe.bind((host, port))
        except OSError as exc:
            if exc.errno in (errno.EADDRINUSE, errno.EACCES):
                return True
            raise
    return False


def port_answers(port: int, host: str = "127.0.0.1", timeout: float = 1.0) -> bool:
    """True when a TCP connection to ``host:port`` is accepted."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return True
    except OSError:
        return False


def _cmdline(pid: int) -> list[str]:
    try:
        raw = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return []
    return [part.decode(errors="replace") for part in raw.split(b"\0") if part]


def _state(pid: int) -> str:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    return stat.rsplit(")", 1)[-1].split()[0]


def is_server(pid: int, home: Path) -> bool:
    """True when ``pid`` is a live Neo4j server process running with ``home`` as its home."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    if _state(pid) in ("Z", "X", ""):
        _reap(pid)
        return False
    args = _cmdline(pid)
    return ENTRY_POINT in args and f"--home-dir={home}" in args


def _reap(pid: int) -> None:
    """Collect ``pid`` if it is our own exited child (a zombie), else do nothing."""
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        pass


def terminate(pid: int, home: Path, timeout: float) -> bool:
    """SIGTERM ``pid`` and wait up to ``timeout`` s; SIGKILL after that. True when it ended cleanly."""
    if not is_server(pid, home):
        return True
    os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        _reap(pid)
        if not is_server(pid, home):
            return True
        time.sleep(0.2)
    os.kill(pid, signal.SIGKILL)
    for _ in range(50):
        _reap(pid)
        if not is_server(pid, home):
            break
        time.sleep(0.1)
    return False


_ERROR_LINE = re.compile(r"ERROR|Error|Exception|Caused by:|Invalid|Unrecognized|[Cc]ould not|[Ff]ailed")
_JVM_NOISE = re.compile(r"^\[[0-9.]+s\]\[(warning|info|debug|trace)\]")
"""The JVM's own unified-logging lines (``[4.9s][warning][cds] …``): class-archive chatter, never the cause."""
_TELLING = re.compile(r"\bERROR\b|Exception|memory", re.IGNORECASE)


def last_error(log: Path, limit: int = 400) -> str:
    """The line of a server log that explains why it stopped (the root cause if there is one), or ``""``.

    JVM warnings (a first start without a class archive prints hundreds of ``[warning][cds]`` lines
    after the server's own error) are skipped; a line naming an error, an exception or memory is
    preferred to one that merely looks like a failure."""
    try:
        lines = log.read_text(errors="replace").splitlines()[-2000:]
    except OSError:
        return ""
    found = [line.strip() for line in lines if not _JVM_NOISE.match(line.strip()) and _ERROR_LINE.search(line)]
    causes = [line for line in found if line.startswith("Caused by:")]
    if causes:
        return causes[-1][:limit]
    telling = [line for line in found if _TELLING.search(line)]
    return " | ".join((telling or found)[-2:])[:limit]
