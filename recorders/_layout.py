"""Where the events of a log are: from the summary of a complete file, or by a linear scan.

A complete file (it ends with the MCAP magic) is located through its footer, summary
(CRC-checked), statistics and chunk index; its data section CRC is verified too. A file
without a footer (a crashed writer) is scanned record by record from the start, up to the
last whole chunk. Either way the result is a :class:`Layout`: the chunks in file order and
the facts the status needs. Nothing here decodes event JSON.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mcap.opcode import Opcode
from mcap.records import Chunk, Header, Message, Metadata

from mhbp.errors import LogCorruptError
from recorders import _format as fmt
from recorders import _journal
from recorders._mcap_io import (
    MAGIC,
    NOT_A_LOG,
    RECORD_HEAD,
    Incomplete,
    Source,
    chunk_records,
    opcode_name,
    read_record,
)

_FOOTER_LEN = RECORD_HEAD + 20
_DATA_END_LEN = RECORD_HEAD + 4


@dataclass
class Layout:
    """The structure of one log, as found by :func:`locate`."""

    complete: bool
    chunks: list[int] = field(default_factory=list)
    """Byte offsets of the chunk records, in file order."""
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    message_count: int = 0
    kinds: dict[str, int] = field(default_factory=dict)
    """Event kind → number of events."""
    last_t_ns: int = 0
    last_kind: str | None = None
    last_data: bytes = b""
    """Kind and JSON bytes of the last event (to tell how the run ended)."""
    stopped: str = ""
    """For a truncated file: why the scan stopped."""
    end: int = 0
    """Byte offset where the readable data section ends."""
    journal: list[tuple[str, Message]] = field(default_factory=list)
    """For a truncated file: ``(kind, message)`` of the events after its last whole chunk that its
    journal (``LOG.journal``, see :mod:`recorders._journal`) holds, in order."""
    journal_note: str | None = None
    """For a truncated file: one line on what its journal added, or why it was refused."""
    header_data: bytes | None = None
    """JSON bytes of event 0 (a truncated file's journal is bound to them)."""


def locate(src: Source, *, scan: bool = False) -> Layout:
    """Find the chunks of ``src``.

    ``scan=True`` (salvage, for recovery) ignores any summary, scans linearly and stops at
    the first damaged record instead of failing, keeping the whole chunks before it.
    """
    if src.size < len(MAGIC) or src.read_at(0, len(MAGIC)) != MAGIC:
        if src.size < len(MAGIC) and MAGIC.startswith(src.read_at(0, src.size)):
            raise src.corrupt(src.size, "the file ends inside the MCAP magic: no run header was written", NOT_A_LOG)
        raise src.corrupt(0, "bad magic, this is not an MCAP file", NOT_A_LOG)
    complete = (
        not scan
        and src.size >= 2 * len(MAGIC) + _FOOTER_LEN + _DATA_END_LEN
        and src.read_at(src.size - len(MAGIC), len(MAGIC)) == MAGIC
    )
    return _from_summary(src) if complete else _by_scan(src, forced=scan)


def _check_header(src: Source) -> int:
    try:
        opcode, header, after = read_record(src, len(MAGIC), src.size)
    except Incomplete:
        raise src.corrupt(len(MAGIC), "the file ends inside the MCAP header record") from None
    if opcode != Opcode.HEADER:
        raise src.corrupt(len(MAGIC), f"expected the MCAP header record, found {opcode_name(opcode)}")
    assert isinstance(header, Header)
    if header.profile != fmt.PROFILE:
        raise src.corrupt(len(MAGIC), f"MCAP profile is {header.profile!r}, not {fmt.PROFILE!r}: not an mHBP log", NOT_A_LOG)
    return after


class _Chunks:
    """Walks chunks in file order, tracking channels, counts and the last message."""

    def __init__(self, src: Source, layout: Layout) -> None:
        self.src = src
        self.layout = layout
        self.kinds_by_channel: dict[int, str] = {}

    def add(self, offset: int, chunk: Chunk) -> None:
        lay = self.layout
        for opcode, record in list(chunk_records(self.src, offset, chunk)):  # all checked before any counts
            if opcode == Opcode.CHANNEL:
                self.kinds_by_channel[record.id] = fmt.channel_kind(record.topic, record.metadata)
            elif opcode == Opcode.MESSAGE:
                assert isinstance(record, Message)
                kind = self.kinds_by_channel.get(record.channel_id)
                if kind is None:
                    raise self.src.corrupt(offset, f"message on unknown channel {record.channel_id} in chunk")
                if not lay.message_count:
                    lay.header_data = record.data
                lay.kinds[kind] = lay.kinds.get(kind, 0) + 1
                lay.message_count += 1
                lay.last_t_ns = record.log_time
                lay.last_kind, lay.last_data = kind, record.data
        lay.chunks.append(offset)


def _by_scan(src: Source, *, forced: bool, until: int | None = None) -> Layout:
    """Linear scan; ``until`` = the data-end offset of a complete file whose every record must be whole."""
    layout = Layout(complete=False)
    walker = _Chunks(src, layout)
    pos = _check_header(src)
    limit = src.size if until is None else until
    layout.stopped = f"the file ends at byte {src.size} without a footer"
    while pos < limit:
        try:
            opcode, record, after = read_record(src, pos, limit)
            if opcode == Opcode.CHUNK:
                walker.add(pos, record)
            elif opcode == Opcode.METADATA:
                assert isinstance(record, Metadata)
                layout.metadata[record.name] = record.metadata
            elif opcode == Opcode.DATA_END:
                layout.stopped = (
                    f"the data section ends at byte {pos}; the summary after it was not read"
                    if forced
                    else f"the data section ends at byte {pos} but the summary and footer are missing"
                )
                break
            elif opcode != Opcode.MESSAGE_INDEX:
                raise src.corrupt(pos, f"unexpected {opcode_name(opcode)} record in the data section")
        except Incomplete as cut:
            if until is not None:
                raise src.corrupt(cut.offset, cut.what) from None
            layout.stopped = f"the file ends inside a record at byte {cut.offset} (writer killed?)"
            break
        except LogCorruptError as exc:
            if not forced:
                raise
            layout.stopped = f"reading stopped at damage: {exc.message}"
            break
        pos = after
    layout.end = pos
    if until is None:
        _add_journal(src, walker)
    return layout


def _add_journal(src: Source, walker: _Chunks) -> None:
    """Append the events of the journal (``LOG.journal``) that provably continue the chunks (a writer
    killed mid-chunk), or say in ``stopped`` why it was refused (see :mod:`recorders._journal`)."""
    lay = walker.layout
    path = fmt.journal_path(src.path)
    found = _journal.read(
        src,
        end=lay.end,
        count=lay.message_count,
        last_t_ns=lay.last_t_ns,
        kinds_by_channel=dict(walker.kinds_by_channel),
        header_data=lay.header_data,
        run_id=lay.metadata.get(fmt.HEADER_METADATA, {}).get("run_id"),
    )
    if found.refused is not None:
        lay.journal_note = f"{path.name} refused: {found.refused}; only the log's own chunks are read"
        lay.stopped += f"; the journal {lay.journal_note}"
        return
    for kind, message in found.events:
        lay.journal.append((kind, message))
        lay.kinds[kind] = lay.kinds.get(kind, 0) + 1
        lay.message_count += 1
        lay.last_t_ns = message.log_time
        lay.last_kind, lay.last_data = kind, message.data
    if found.events:
        lay.journal_note = f"{path.name}: {len(found.events)} events after the last whole chunk"
        lay.stopped += f"; {len(found.events)} more events from the journal {path.name}"


def _from_summary(src: Source) -> Layout:
    layout = Layout(complete=True)
    footer_at = src.size - len(MAGIC) - _FOOTER_LEN
    opcode, footer, _ = _whole(src, footer_at, src.size - len(MAGIC))
    if opcode != Opcode.FOOTER:
        raise src.corrupt(footer_at, f"expected the footer record, found {opcode_name(opcode)}")
    header_end = _check_header(src)
    start, offsets_at = footer.summary_start, footer.summary_offset_start
    if not header_end + _DATA_END_LEN <= start <= footer_at:
        raise src.corrupt(footer_at, f"footer points to a summary at byte {start}, outside the file's body")
    if offsets_at and not start <= offsets_at <= footer_at:
        raise src.corrupt(footer_at, f"footer points to summary offsets at byte {offsets_at}, outside the summary")
    # a stored CRC of 0 means "not computed" (MCAP spec); mHBP's writer always computes them
    crc = src.crc32(start, footer_at + RECORD_HEAD + 16) if footer.summary_crc else 0
    if crc != footer.summary_crc:
        raise src.corrupt(start, f"bad summary CRC (stored 0x{footer.summary_crc:08x}, computed 0x{crc:08x})")
    data_end = start - _DATA_END_LEN
    opcode, end_record, _ = _whole(src, data_end, start)
    if opcode != Opcode.DATA_END:
        raise src.corrupt(data_end, f"expected the data-end record, found {opcode_name(opcode)}")
    crc = src.crc32(0, data_end) if end_record.data_section_crc else 0
    if crc != end_record.data_section_crc:
        _by_scan(src, forced=False, until=data_end)  # raises naming the damaged record, if it can tell
        raise src.corrupt(
            data_end,
            f"bad data section CRC (stored 0x{end_record.data_section_crc:08x}, computed 0x{crc:08x}); "
            "the chunks are intact, so the damage is in an index or metadata record",
        )

    channels: dict[int, str] = {}
    statistics = None
    chunk_ranges: list[tuple[int, int]] = []
    metadata_ranges: list[tuple[int, int]] = []
    pos = start
    while pos < footer_at:
        opcode, record, after = _whole(src, pos, footer_at)
        if opcode == Opcode.CHANNEL:
            channels[record.id] = fmt.channel_kind(record.topic, record.metadata)
        elif opcode == Opcode.STATISTICS:
            statistics = record
        elif opcode == Opcode.CHUNK_INDEX:
            chunk_ranges.append((record.chunk_start_offset, record.chunk_length))
        elif opcode == Opcode.METADATA_INDEX:
            metadata_ranges.append((record.offset, record.length))
        elif opcode not in (Opcode.SCHEMA, Opcode.SUMMARY_OFFSET, Opcode.ATTACHMENT_INDEX):
            raise src.corrupt(pos, f"unexpected {opcode_name(opcode)} record in the summary")
        pos = after
    if statistics is None:
        raise src.corrupt(start, "the summary has no statistics record")

    previous_end = header_end
    for offset, length in sorted(chunk_ranges):
        if offset < previous_end or length < RECORD_HEAD or offset + length > data_end:
            raise src.corrupt(offset, f"chunk index entry ({length} bytes) overlaps another record or leaves the data section")
        opcode, _, after = _whole(src, offset, offset + length)
        if opcode != Opcode.CHUNK or after != offset + length:
            raise src.corrupt(offset, "chunk index points at something that is not a whole chunk")
        layout.chunks.append(offset)
        previous_end = after
    if len(layout.chunks) != statistics.chunk_count:
        raise src.corrupt(start, f"statistics count {statistics.chunk_count} chunks, the index {len(layout.chunks)}")
    for offset, length in metadata_ranges:
        opcode, record, after = _whole(src, offset, min(offset + length, data_end))
        if opcode != Opcode.METADATA or after != offset + length:
            raise src.corrupt(offset, "metadata index points at something that is not a metadata record")
        layout.metadata[record.name] = record.metadata

    layout.end = data_end
    layout.message_count = statistics.message_count
    layout.last_t_ns = statistics.message_end_time
    for channel_id, count in sorted(statistics.channel_message_counts.items()):
        kind = channels.get(channel_id)
        if kind is None:
            raise src.corrupt(start, f"statistics count messages on channel {channel_id}, which the summary lacks")
        layout.kinds[kind] = layout.kinds.get(kind, 0) + count
    if sum(layout.kinds.values()) != layout.message_count:
        raise src.corrupt(start, "statistics: per-channel counts do not add up to the message count")
    if layout.chunks:
        _last_message(src, layout, channels)
    return layout


def _last_message(src: Source, layout: Layout, channels: dict[int, str]) -> None:
    offset = layout.chunks[-1]
    _, chunk, _ = _whole(src, offset, src.size)
    for opcode, record in chunk_records(src, offset, chunk):
        if opcode == Opcode.CHANNEL:
            channels.setdefault(record.id, fmt.channel_kind(record.topic, record.metadata))
        elif opcode == Opcode.MESSAGE:
            layout.last_kind, layout.last_data = channels.get(record.channel_id), record.data


def _whole(src: Source, offset: int, limit: int) -> tuple[int, object, int]:
    """A record that must lie entirely before ``limit`` (in a complete file, a cut is corruption)."""
    try:
        return read_record(src, offset, limit)
    except Incomplete as cut:
        raise src.corrupt(cut.offset, cut.what) from None
