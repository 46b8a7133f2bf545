"""The side journal of a log being written: its format, and reading it back bound and checked
(private to ``recorders``; the writer's side is in :mod:`recorders.writer`).

While a chunk is open, :meth:`~recorders.writer.LogWriter.sync` appends the chunk's new MCAP
records (schema, channel, message, exactly as the chunk will hold them) to ``LOG.journal``; when
the chunk reaches the log the journal is emptied and starts again. The log's bytes never depend
on it. A journal is only believed if it provably continues *this* log, so each one is bound to
its log and checksummed record by record (all integers little-endian, as in MCAP)::

    magic        8 bytes   b"\\x89MHBPJ1\\n"  (format 1; the writer of mhbp-recorder/2 before it wrote
                           bare MCAP records, see below)
    head length  u32       L, the bytes of the head fields that follow
    head         L bytes   u64 chunk offset: the log's length when the open chunk began, which is
                               where that chunk will start
                           u32 log CRC: CRC-32 of the log's bytes before that offset
                           u32 first event: the index of the open chunk's first event
                           32 bytes SHA-256 of the run header (event 0's JSON bytes in the log)
                           u32-prefixed UTF-8 run id
    head CRC     u32       CRC-32 of the magic, the head length and the head
    records      …         one per sync: u32 length N, u32 CRC-32 of the N bytes, then the N bytes
                           (whole MCAP records of the open chunk, in order)

A reader of a truncated log (one without a footer) takes the journal's events only if all of this
holds: the run id and the header hash are the log's, the chunk offset is where the log's readable
chunks end and the log's bytes before it have the stored CRC, the first event follows the last
event of the chunks, every record's CRC is right, and every message continues the sequence.
Otherwise the journal is *refused*: the log is read from its own chunks only, and the status says
why in one line. A journal whose chunk already reached the log (the writer was killed between the
two) is *stale*: bound, and every event in it is in the log, so it adds nothing. A journal that
ends inside a record is what a writer killed while syncing leaves: the whole records before the
cut are read (the cut one was never reported durable).

A journal of the earlier format (bare MCAP records from the first byte, no binding, no checksums)
cannot be verified, so it is refused like a foreign one; to use one, recover the log with the
mHBP that wrote it.
"""

from __future__ import annotations

import hashlib
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from mcap.opcode import Opcode
from mcap.records import Channel, Message

from mhbp.errors import LogCorruptError
from recorders import _format as fmt
from recorders._mcap_io import MAX_CHUNK_BYTES, MESSAGE_HEAD, RECORD_HEAD, Source, parse

MAGIC = b"\x89MHBPJ1\n"
_FIXED = struct.Struct("<QII32s")
"""Chunk offset, log CRC, first event, header SHA-256."""
_U32 = struct.Struct("<I")
FRAME = struct.Struct("<II")
"""A journal record's length and CRC-32."""
_MESSAGE = struct.Struct("<HIQQ")
_MAX_HEAD = 64 * 1024
_OLD_OPCODES = (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE)
"""What the first byte of an earlier-format journal is (its first record's opcode)."""
MAX_BYTES = MAX_CHUNK_BYTES + fmt.MAX_EVENT_BYTES + 1024 * 1024
"""Largest journal read: one open chunk (the writer closes it past ``chunk_size``) and its framing."""


def header_hash(header_data: bytes) -> bytes:
    """SHA-256 of the run header's JSON bytes (event 0 as the log holds it)."""
    return hashlib.sha256(header_data).digest()


def head(chunk_offset: int, log_crc: int, first_event: int, header_sha256: bytes, run_id: str) -> bytes:
    """The magic and head that start a journal (see the module docstring)."""
    run = run_id.encode()
    body = _FIXED.pack(chunk_offset, log_crc, first_event, header_sha256) + _U32.pack(len(run)) + run
    start = MAGIC + _U32.pack(len(body)) + body
    return start + _U32.pack(zlib.crc32(start))


@dataclass
class Continuation:
    """What a journal adds to the chunks of a truncated log."""

    events: list[tuple[str, Message]] = field(default_factory=list)
    """``(kind, message)`` of the events after the last whole chunk, in order."""
    refused: str | None = None
    """Why the journal was refused (one line), or None."""


class _Refused(Exception):
    pass


def read(src: Source, *, end: int, count: int, last_t_ns: int, kinds_by_channel: dict[int, str],
         header_data: bytes | None, run_id: str | None) -> Continuation:
    """The events the journal of ``src`` adds after the log's readable chunks (see the module
    docstring). ``end``: where the log's readable data ends; ``count``: events in its chunks;
    ``header_data``: event 0's JSON bytes; ``run_id``: the log's run id (None if it has no copy of
    its header). ``kinds_by_channel`` gains the journal's channels."""
    path = fmt.journal_path(src.path)
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_BYTES + 1)
    except OSError:
        return Continuation()
    try:
        return _read(src, data, end=end, count=count, last_t_ns=last_t_ns, kinds_by_channel=kinds_by_channel,
                     header_data=header_data, run_id=run_id)
    except _Refused as why:
        return Continuation(refused=str(why))


def _read(src: Source, data: bytes, *, end: int, count: int, last_t_ns: int, kinds_by_channel: dict[int, str],
          header_data: bytes | None, run_id: str | None) -> Continuation:
    if not data or (len(data) < len(MAGIC) and MAGIC.startswith(data)):
        return Continuation()  # nothing synced since the last chunk, or killed while starting the journal
    if data[0] in _OLD_OPCODES:
        raise _Refused("it is in the earlier, unchecked journal format (no binding to its log, no checksums)")
    if data[: len(MAGIC) - 2] != MAGIC[:-2]:
        raise _Refused("it is not an mHBP journal (bad magic)")
    if data[: len(MAGIC)] != MAGIC:
        raise _Refused(f"its format {data[len(MAGIC) - 2:len(MAGIC) - 1]!r} is not the one this mHBP reads (1)")
    if len(data) > MAX_BYTES:
        raise _Refused(f"it is larger ({len(data)} bytes or more) than a journal can be")
    pos = len(MAGIC)
    if len(data) < pos + 4:
        return Continuation()
    (length,) = _U32.unpack_from(data, pos)
    if length > _MAX_HEAD or length < _FIXED.size + 4:
        raise _Refused(f"its head claims {length} bytes")
    if len(data) < pos + 4 + length + 4:
        return Continuation()  # cut inside the head: the first record after it was never written
    body_end = pos + 4 + length
    (stored,) = _U32.unpack_from(data, body_end)
    computed = zlib.crc32(data[:body_end])
    if stored != computed:
        raise _Refused(f"its head has a bad CRC (stored 0x{stored:08x}, computed 0x{computed:08x})")
    chunk_offset, log_crc, first_event, sha = _FIXED.unpack_from(data, pos + 4)
    (run_length,) = _U32.unpack_from(data, pos + 4 + _FIXED.size)
    run_start = pos + 4 + _FIXED.size + 4
    if run_start + run_length != body_end:
        raise _Refused("its head's run id does not fill the head")
    try:
        journal_run = data[run_start:body_end].decode()
    except UnicodeDecodeError:
        raise _Refused("its run id is not UTF-8") from None

    if run_id is not None and journal_run != run_id:
        raise _Refused(f"it belongs to run {journal_run!r}, not to this log's run {run_id!r}")
    if header_data is None or sha != header_hash(header_data):
        raise _Refused(f"it was written for another log of run {journal_run!r} (its run header differs)")
    if chunk_offset > end:
        raise _Refused(f"it continues the log after byte {chunk_offset}, but the log's readable data ends at byte {end}")
    crc = src.crc32(0, chunk_offset)
    if crc != log_crc:
        raise _Refused(f"the log's bytes before byte {chunk_offset} are not the ones it was written after "
                       f"(CRC 0x{crc:08x}, the journal says 0x{log_crc:08x})")
    if chunk_offset < end:
        return Continuation()  # stale: its chunk reached the log, and every event in it with it
    if first_event != count:
        raise _Refused(f"it starts at event {first_event}, but the log's chunks hold events 0 to {count - 1}")

    out = Continuation()
    pos = body_end + 4
    number = 0
    expected, last_t = count, last_t_ns
    while len(data) - pos >= FRAME.size:
        size, stored = FRAME.unpack_from(data, pos)
        start = pos + FRAME.size
        if size > len(data) - start:
            break  # cut: the writer was killed while appending this record
        payload = data[start : start + size]
        computed = zlib.crc32(payload)
        if stored != computed:
            raise _Refused(f"record {number} (journal byte {pos}) has a bad CRC "
                           f"(stored 0x{stored:08x}, computed 0x{computed:08x})")
        expected, last_t = _records(src, payload, number, out, kinds_by_channel, expected, last_t)
        number += 1
        pos = start + size
    return out


def _records(src: Source, payload: bytes, number: int, out: Continuation, kinds_by_channel: dict[int, str],
             expected: int, last_t: int) -> tuple[int, int]:
    """Append the events of one journal record (whole MCAP records) to ``out``."""
    pos = 0
    while pos < len(payload):
        where = f"record {number}, inner byte {pos}"
        if len(payload) - pos < RECORD_HEAD:
            raise _Refused(f"{where}: an MCAP record cut short")
        opcode, length = struct.unpack_from("<BQ", payload, pos)
        start = pos + RECORD_HEAD
        if length > len(payload) - start:
            raise _Refused(f"{where}: an MCAP record runs past the journal record")
        body = payload[start : start + length]
        if opcode == Opcode.MESSAGE:
            if length < MESSAGE_HEAD:
                raise _Refused(f"{where}: a message record cut short")
            channel_id, sequence, log_time, publish_time = _MESSAGE.unpack_from(body)
            kind = kinds_by_channel.get(channel_id)
            if kind is None:
                raise _Refused(f"{where}: event {sequence} is on unknown channel {channel_id}")
            if sequence != expected or log_time < last_t:
                raise _Refused(f"{where}: event {sequence} at t_ns={log_time} does not continue the log "
                               f"(event {expected}, at t_ns >= {last_t}, comes next)")
            out.events.append((kind, Message(channel_id, log_time, body[MESSAGE_HEAD:], publish_time, sequence)))
            expected, last_t = expected + 1, log_time
        elif opcode in (Opcode.CHANNEL, Opcode.SCHEMA):
            try:
                record = parse(src, 0, opcode, body)
            except LogCorruptError:
                raise _Refused(f"{where}: a malformed {Opcode(opcode).name.lower()} record") from None
            if isinstance(record, Channel):
                kinds_by_channel.setdefault(record.id, fmt.channel_kind(record.topic, record.metadata))
        else:
            raise _Refused(f"{where}: a record of type 0x{opcode:02x}, which a chunk does not hold")
        pos = start + length
    return expected, last_t
