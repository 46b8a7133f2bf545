"""SIGINT as a flag: the first one asks to stop cleanly, a second one raises ``KeyboardInterrupt``."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any


@contextmanager
def sigint_flag() -> Iterator[Callable[[], bool]]:
    """Yield a callable telling whether SIGINT arrived; the first SIGINT only sets the flag, a second
    raises ``KeyboardInterrupt``. Off the main thread (where no handler can be installed) the flag
    never sets. Used by the sweep's driver (Ctrl-C) and its workers (``ray.cancel()`` sends SIGINT)."""
    flag = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield flag.is_set
        return

    def handler(signum: int, frame: Any) -> None:
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag.is_set
    finally:
        signal.signal(signal.SIGINT, previous)
