"""The system calls the log writer and ``mhbp log recover`` write with, in one place.

Unbuffered on purpose: a call that returns has handed its bytes to the OS (a killed process keeps
them), and one that raises has handed over nothing more than the disk took, with no buffer left
behind to be flushed, half, at close. The fault tests inject ``OSError(ENOSPC)`` here, call by call
(``tests/recorders/io_faults.py``); nothing else should need this module.
"""

from __future__ import annotations

import os
from pathlib import Path

_CREATE = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0)


def create(path: Path) -> int:
    """Open ``path`` for writing, created empty (or emptied), as ``open(path, "wb")`` would."""
    return os.open(path, _CREATE, 0o666)


def write(fd: int, data: bytes | bytearray) -> None:
    """Write all of ``data`` at the file's position (a short write is continued; an error raises)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def rewind(fd: int) -> None:
    """Empty the file and go back to its start."""
    os.ftruncate(fd, 0)
    os.lseek(fd, 0, os.SEEK_SET)


def fsync(fd: int) -> None:
    os.fsync(fd)


def close(fd: int) -> None:
    os.close(fd)


def replace(source: Path, target: Path) -> None:
    os.replace(source, target)
