"""A full disk, one system call at a time: :class:`Faults` fails the chosen call into
:mod:`recorders.files` (where the log writer and ``mhbp log recover`` do all their writing) with
``OSError(ENOSPC)``."""

from __future__ import annotations

import errno
import os
from collections.abc import Callable
from typing import Any

import pytest

from recorders import files


class Faults:
    """Counts the calls into ``recorders.files`` and fails call number ``at`` (see :meth:`arm`) with
    ``ENOSPC``; a failing write first writes half its bytes, as a disk that fills up does."""

    NAMES = ("create", "write", "rewind", "fsync", "replace")

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.at: int | None = None
        self.calls: list[str] = []
        for name in self.NAMES:
            monkeypatch.setattr(files, name, self._wrap(name, getattr(files, name)))

    def arm(self, at: int | None) -> None:
        """Fail call number ``at`` from now on (None: fail none); the count starts again."""
        self.at, self.calls = at, []

    def _wrap(self, name: str, real: Callable[..., Any]) -> Callable[..., Any]:
        def call(*args: Any) -> Any:
            self.calls.append(name)
            if len(self.calls) - 1 == self.at:
                if name == "write":
                    real(args[0], bytes(args[1][: len(args[1]) // 2]))
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return real(*args)

        return call
