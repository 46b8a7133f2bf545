"""The log reader: typed events in log order, from complete or truncated files.

Log order is file order: the writer only accepts events whose ``t_ns`` never decreases
and numbers them 0, 1, 2 … (MCAP ``sequence``), so file order is also the
``(t_ns, index)`` order. The reader checks both while it reads and refuses a file that
breaks them. A complete file is located through its summary and index; a file without
a footer (the writer was killed) is read by a linear scan up to its last whole chunk
and reported as truncated. Bad bytes give one :class:`~mhbp.errors.LogCorruptError`
naming the byte offset; an unknown kind or newer version a
:class:`~mhbp.errors.LogVersionError`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from mcap.opcode import Opcode

from mhbp.errors import LogCorruptError, LogError
from recorders import _format as fmt
from recorders._layout import Layout, locate
from recorders._mcap_io import DAMAGED, Incomplete, Source, chunk_records, read_record

OUT_OF_ORDER = (
    "the events are not numbered and ordered as mHBP's writer writes them, so the file was edited "
    "or written by another program; `mhbp log recover` cannot repair that: record the run again"
)
from recorders.events import Event, RunEnded, RunStarted, decode


@dataclass(frozen=True)
class LogStatus:
    """How a log ended and how much of it is readable."""

    complete: bool
    """True when the file has its summary and footer (the writer finished it)."""
    count: int
    """Events readable, the header included."""
    last_t_ns: int
    """Simulation time of the last readable event."""
    message: str
    """One line for people: ``complete: …`` or ``truncated after event N at t=… s: …``."""
    kinds: dict[str, int] = field(default_factory=dict)
    """Event kind → number of readable events of that kind."""
    ended: str | None = None
    """The ``RunEnded`` reason when the last event is one, else None."""
    journal: str | None = None
    """For a truncated log: one line on its side journal (the events it added, or why it was refused
    and the log read from its own chunks only); None when it has none or it added nothing."""


class LogReader:
    """An opened log: its header, its status and its events (each call reads the file again)."""

    def __init__(self, path: Path, layout: Layout) -> None:
        self.path = path
        self._layout = layout
        self.header = self._read_header()
        self._status = self._make_status()

    @property
    def metadata(self) -> dict[str, dict[str, str]]:
        """The MCAP metadata records of the file (``mhbp.run_header``, ``mhbp.writer`` …)."""
        return {name: dict(values) for name, values in self._layout.metadata.items()}

    def status(self) -> LogStatus:
        """Complete or truncated, how many events, the last ``t_ns`` and a one-line message."""
        return self._status

    def events(self) -> Iterator[Event]:
        """Every readable event as a typed object, header first (index 0), in log order."""
        for _, event in self.indexed():
            yield event

    def indexed(self) -> Iterator[tuple[int, Event]]:
        """Like :meth:`events`, with each event's index."""
        for offset, index, kind, t_ns, data in self._records():
            event = self._decode(offset, index, kind, data)
            if event.t_ns != t_ns:
                raise self._corrupt(offset, f"event {index} says t_ns={event.t_ns} but is logged at {t_ns}", OUT_OF_ORDER)
            yield index, event

    def raw(self) -> Iterator[tuple[int, str, int, bytes]]:
        """``(index, kind, t_ns, JSON bytes)`` of every readable event, without decoding the JSON."""
        for _, index, kind, t_ns, data in self._records():
            yield index, kind, t_ns, data

    # ------------------------------------------------------------------ internals

    def _records(self) -> Iterator[tuple[int, int, str, int, bytes]]:
        """``(chunk offset, index, kind, t_ns, data)`` of every message, checked for order."""
        with _open(self.path) as src:
            channels: dict[int, str] = {}
            index = 0
            last_t = 0
            for offset in self._layout.chunks:
                try:
                    _, chunk, _ = read_record(src, offset, src.size)
                except Incomplete as cut:
                    raise src.corrupt(cut.offset, f"{cut.what} (the file changed since it was opened)") from None
                for opcode, record in chunk_records(src, offset, chunk):
                    if opcode == Opcode.CHANNEL:
                        channels[record.id] = fmt.channel_kind(record.topic, record.metadata)
                        continue
                    if opcode != Opcode.MESSAGE:
                        continue
                    kind = channels.get(record.channel_id)
                    if kind is None:
                        raise src.corrupt(offset, f"event {index} is on unknown channel {record.channel_id}")
                    if record.sequence != index:
                        raise src.corrupt(offset, f"event {index} carries sequence number {record.sequence}", OUT_OF_ORDER)
                    if record.log_time < last_t:
                        raise src.corrupt(offset, f"event {index} goes back in time ({record.log_time} < {last_t} ns)", OUT_OF_ORDER)
                    if (kind == RunStarted.KIND) != (index == 0):  # here, so info, cat and project agree
                        what = "not the run header" if index == 0 else "only event 0 is the run header"
                        raise src.corrupt(offset, f"event {index} is a {kind}; {what}", OUT_OF_ORDER)
                    last_t = record.log_time
                    yield offset, index, kind, record.log_time, record.data
                    index += 1
            for kind, record in self._layout.journal:  # events after the last whole chunk
                if record.sequence != index or record.log_time < last_t:
                    raise src.corrupt(self._layout.end, f"journal event {index} is out of order")
                last_t = record.log_time
                yield self._layout.end, index, kind, record.log_time, record.data
                index += 1
            if index != self._layout.message_count:
                raise src.corrupt(
                    self._layout.end, f"the summary counts {self._layout.message_count} events, the chunks hold {index}"
                )

    def _corrupt(self, offset: int, what: str, hint: str = DAMAGED) -> LogCorruptError:
        return LogCorruptError(f"{self.path}, byte {offset}: {what}", hint=hint)

    def _decode(self, offset: int, index: int, kind: str, data: bytes) -> Event:
        try:
            return decode(kind, data)
        except LogError as exc:
            raise type(exc)(f"{self.path}, chunk at byte {offset}, event {index}: {exc.message}", hint=exc.hint) from None

    def _read_header(self) -> RunStarted:
        first = None
        if self._layout.chunks:
            records = self._records()
            try:
                first = next(records, None)
            finally:
                records.close()
        if first is None:
            raise self._corrupt(
                self._layout.end,
                "no whole chunk before the end of the readable data, so no run header "
                "(the writer stopped before its first flush)",
            )
        offset, index, kind, _, data = first
        if kind != RunStarted.KIND:
            raise self._corrupt(offset, f"event 0 is a {kind}, not the run header")
        header = self._decode(offset, index, kind, data)
        assert isinstance(header, RunStarted)
        copy = self._layout.metadata.get(fmt.HEADER_METADATA)
        if copy is not None and fmt.header_from_metadata(copy, f"{self.path}, byte {offset}") != header:
            raise self._corrupt(offset, f"event 0 differs from its copy in the '{fmt.HEADER_METADATA}' metadata")
        return header

    def _make_status(self) -> LogStatus:
        lay = self._layout
        ended = None
        if lay.last_kind == RunEnded.KIND:
            last = self._decode(lay.chunks[-1], lay.message_count - 1, lay.last_kind, lay.last_data)
            assert isinstance(last, RunEnded)
            ended = last.reason
        seconds = (lay.last_t_ns - self.header.t_ns) / 1e9
        if lay.complete:
            how = f"ended: {ended}" if ended is not None else "no run_ended event"
            message = f"complete: {lay.message_count} events over {seconds:.3f} s of simulation, {how}"
        else:
            message = (
                f"truncated after event {lay.message_count - 1} at t={lay.last_t_ns / 1e9:.3f} s: "
                f"{lay.message_count} events kept; {lay.stopped}"
            )
        return LogStatus(
            complete=lay.complete,
            count=lay.message_count,
            last_t_ns=lay.last_t_ns,
            message=message,
            kinds=dict(sorted(lay.kinds.items())),
            ended=ended,
            journal=lay.journal_note,
        )


def open_log(path: Path, *, scan: bool = False) -> LogReader:
    """Open a log (complete or truncated).

    ``scan=True`` is salvage mode, for recovery: the summary is ignored, the file is read
    linearly and reading stops at the first damaged record, keeping the chunks before it.
    """
    path = Path(path)
    with _open(path) as src:
        layout = locate(src, scan=scan)
    return LogReader(path, layout)


def read_events(path: Path) -> tuple[list[Event], LogStatus]:
    """All readable events of a log, in log order, and its status."""
    reader = open_log(path)
    return list(reader.events()), reader.status()


def _open(path: Path) -> Source:
    if not path.exists():
        raise LogError(f"{path}: no such log file")
    if not path.is_file():
        raise LogError(f"{path}: not a regular file")
    try:
        return Source(path)
    except OSError as exc:
        raise LogError(f"{path}: cannot read the log ({exc.strerror or exc})") from None
