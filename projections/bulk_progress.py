"""How ``mhbp project --rebuild`` shows its progress on stderr (each class is a
:class:`projections.bulk_rebuild.Progress`): a rich bar per stage on a terminal; when stderr is a
pipe or a file, a line every few seconds while a stage runs and one when it ends (a refusal in the
first seconds prints nothing but its error line)."""

from __future__ import annotations

import sys
import time
from typing import TextIO

LINE_EVERY_S = 5.0
"""Seconds between two progress lines of one stage when stderr is not a terminal."""


class Lines:
    """Periodic plain lines: ``rebuild: reading logs 12,345/67,890 (18%)``."""

    def __init__(self, out: TextIO | None = None) -> None:
        self.out = out or sys.stderr
        self.name = ""
        self.total = 1.0
        self.done = 0.0
        self.began = 0.0
        self.last = 0.0

    def _line(self, text: str) -> None:
        print(f"rebuild: {text}", file=self.out, flush=True)

    def _end_stage(self) -> None:
        if self.name:
            self._line(f"{self.name} done in {time.monotonic() - self.began:.1f} s")

    def stage(self, name: str, total: float) -> None:
        self._end_stage()
        self.name, self.total, self.done = name, float(total) or 1.0, 0.0
        self.began = self.last = time.monotonic()

    def update(self, done: float) -> None:
        self.done = done
        now = time.monotonic()
        if now - self.last >= LINE_EVERY_S:
            self.last = now
            amount = f"{done:,.0f}/{self.total:,.0f} " if self.total > 1 else ""
            self._line(f"{self.name} {amount}({100 * done / self.total:.0f}%)")

    def note(self, message: str) -> None:
        self._line(message)

    def close(self) -> None:
        self._end_stage()
        self.name = ""


class Bars:
    """A rich progress bar per stage (transient: gone when the command ends)."""

    def __init__(self) -> None:
        # deferred: rich only when a terminal shows the bars
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TaskProgressColumn, TextColumn, TimeElapsedColumn

        self.console = Console(stderr=True)
        self.bars = Progress(TextColumn("{task.description:>16}"), BarColumn(), TaskProgressColumn(), TimeElapsedColumn(),
                             console=self.console, transient=True)
        self.task: int | None = None
        self.bars.start()

    def stage(self, name: str, total: float) -> None:
        if self.task is not None:
            self.bars.update(self.task, completed=self.bars.tasks[-1].total)
        self.task = self.bars.add_task(name, total=float(total) or 1.0)

    def update(self, done: float) -> None:
        if self.task is not None:
            self.bars.update(self.task, completed=done)

    def note(self, message: str) -> None:
        self.bars.console.print(message, highlight=False)

    def close(self) -> None:
        self.bars.stop()


class Quiet:
    """No progress at all (``--no-progress``)."""

    def stage(self, name: str, total: float) -> None:
        pass

    def update(self, done: float) -> None:
        pass

    def note(self, message: str) -> None:
        pass

    def close(self) -> None:
        pass


def rebuild_progress(enabled: bool) -> Bars | Lines | Quiet:
    """Bars on a terminal, lines on a pipe, nothing when not ``enabled``."""
    if not enabled:
        return Quiet()
    return Bars() if sys.stderr.isatty() else Lines()
