"""Progress of the steps of seeing a run (re-simulating, rendering, exporting), and how they end
when interrupted.

:class:`StepProgress` draws rich bars on a terminal; when the output is piped (a script, CI, a
notebook cell) it prints one plain line per step every ~5 % or every 10 s, whichever comes first,
and one when the step is done. :func:`stop_signals` turns SIGTERM and SIGHUP into the same
:class:`Interrupted` (a ``KeyboardInterrupt``) that Ctrl-C raises, so every way of stopping a
render or export cleans up the same way; a second signal during the clean-up is ignored.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, TextIO

LINE_EVERY_FRACTION = 0.05
LINE_EVERY_S = 10.0
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(KeyboardInterrupt):
    """A stop asked by a signal: Ctrl-C (SIGINT), ``kill`` (SIGTERM) or a closed terminal (SIGHUP)."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        """128 + the signal's number, as a shell reports a command ended by it (130 for Ctrl-C)."""
        return 128 + self.signum


def signal_of(exc: KeyboardInterrupt) -> int:
    """The signal behind an interruption (a plain ``KeyboardInterrupt`` is Ctrl-C)."""
    return exc.signum if isinstance(exc, Interrupted) else int(signal.SIGINT)


@contextmanager
def stop_signals() -> Iterator[None]:
    """Within the block, SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` once; later ones
    are ignored, so the clean-up the first one started is not cut short (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    raised = []

    def handler(signum: int, frame: Any) -> None:
        if not raised:
            raised.append(signum)
            raise Interrupted(signum)

    previous = {sig: signal.signal(sig, handler) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@dataclass
class _Step:
    description: str
    total: int
    started: float
    done: int = 0
    printed_at: float = 0.0
    printed_done: int = 0
    task: Any = None


@dataclass
class StepProgress:
    """Steps counted in frames: bars on a terminal, plain lines when piped, nothing when ``quiet``."""

    quiet: bool = False
    stream: TextIO | None = None
    """Where the piped lines go (default: stdout)."""
    unit: str = "frames"
    clock: Callable[[], float] = time.monotonic
    terminal: bool | None = None
    """Force bars (True) or lines (False); default: bars when the stream is a terminal."""
    _steps: dict[str, _Step] = field(default_factory=dict)
    _bars: Any = None

    def __post_init__(self) -> None:
        stream = self.stream if self.stream is not None else sys.stdout
        self.stream = stream
        if self.terminal is None:
            self.terminal = bool(getattr(stream, "isatty", lambda: False)())
        if self.terminal and not self.quiet:
            # deferred: rich only for a terminal
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bars = Progress(TextColumn("[bold]{task.description:<14}"), BarColumn(), MofNCompleteColumn(),
                                  TextColumn(self.unit), TimeElapsedColumn(), transient=True)

    def __enter__(self) -> StepProgress:
        if self._bars is not None:
            self._bars.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bars is not None:
            self._bars.__exit__(*exc)

    def start(self, description: str, total: int) -> None:
        step = _Step(description, int(total), self.clock())
        step.printed_at = step.started
        self._steps[description] = step
        if self._bars is not None:
            step.task = self._bars.add_task(description, total=total)

    def update(self, description: str, done: int) -> None:
        """``done`` of the step's ``total`` are finished."""
        step = self._steps.get(description)
        if step is None or self.quiet:
            return
        step.done = done
        if self._bars is not None:
            self._bars.update(step.task, completed=done)
            return
        now = self.clock()
        every = max(1, round(step.total * LINE_EVERY_FRACTION))
        if done >= step.total or done - step.printed_done >= every or now - step.printed_at >= LINE_EVERY_S:
            if done > step.printed_done:
                self._line(step, now)

    def _line(self, step: _Step, now: float) -> None:
        assert self.stream is not None
        share = 100.0 * step.done / step.total if step.total else 100.0
        elapsed = now - step.started
        rate = f", {step.done / elapsed:.1f} {self.unit}/s" if elapsed > 0 and step.done else ""
        self.stream.write(f"{step.description}: {step.done}/{step.total} {self.unit} ({share:.0f}%) "
                          f"in {elapsed:.1f} s{rate}\n")
        self.stream.flush()
        step.printed_at, step.printed_done = now, step.done
