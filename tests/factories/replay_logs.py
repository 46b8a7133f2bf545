"""Helpers of the replay tests: rewrite a copy of a log with one thing changed, keeping it valid MCAP."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from recorders.events import Event, RunEnded, RunStarted
from recorders.reader import read_events
from recorders.writer import LogWriter


def rewrite(
    src: Path,
    dst: Path,
    *,
    header: Callable[[RunStarted], RunStarted] | None = None,
    event: tuple[int, Callable[[Event], Event]] | None = None,
) -> list[Event]:
    """Write ``src``'s events to ``dst`` with the project's writer, changing the header and/or the
    event at one index; returns the events as written."""
    events, _ = read_events(src)
    events = list(events)
    if header is not None:
        events[0] = header(events[0])
    if event is not None:
        index, change = event
        events[index] = change(events[index])
    flush = float(events[0].config.get("run", {}).get("flush_seconds", 1.0))
    ended = events[-1] if isinstance(events[-1], RunEnded) else None
    body = events[1:-1] if ended is not None else events[1:]
    writer = LogWriter(dst, events[0], flush_seconds=flush)
    for e in body:
        writer.write(e)
    writer.close(ended)
    return events
