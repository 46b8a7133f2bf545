"""Bounded, strict access to the records of an MCAP file (private to ``recorders``).

Every length read from the file is checked against the bytes that are really left
before anything is allocated, chunks are decompressed with a hard size cap, and every
way the bytes can be wrong becomes a :class:`LogCorruptError` naming the byte offset.
The record layouts themselves are parsed by the ``mcap`` package's record classes,
run over an in-memory copy of one record body so they can never read past it.
"""

from __future__ import annotations

import io
import struct
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Message,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import MCAP0_MAGIC

from mhbp.errors import LogCorruptError

MAGIC = MCAP0_MAGIC
RECORD_HEAD = 9
"""Opcode (1 byte) + record length (8 bytes)."""
MAX_CHUNK_BYTES = 64 * 1024 * 1024
"""Largest uncompressed chunk this reader accepts; the writer's chunks stay far below it."""
DAMAGED = "the file is damaged; `mhbp log recover IN OUT` keeps the chunks before the damage"
NOT_A_LOG = "give an .mcap log written by `mhbp record`"
MESSAGE_HEAD = 22
"""Channel id, sequence, log time and publish time before a message's data."""
_MESSAGE = struct.Struct("<HIQQ")

_PARSERS: dict[int, Any] = {
    Opcode.HEADER: Header.read,
    Opcode.FOOTER: Footer.read,
    Opcode.SCHEMA: Schema.read,
    Opcode.CHANNEL: Channel.read,
    Opcode.CHUNK: Chunk.read,
    Opcode.MESSAGE_INDEX: MessageIndex.read,
    Opcode.CHUNK_INDEX: ChunkIndex.read,
    Opcode.STATISTICS: Statistics.read,
    Opcode.METADATA: Metadata.read,
    Opcode.METADATA_INDEX: MetadataIndex.read,
    Opcode.SUMMARY_OFFSET: SummaryOffset.read,
    Opcode.DATA_END: DataEnd.read,
}


class Incomplete(Exception):
    """A record runs past the end of the bytes: the file was cut there (internal signal)."""

    def __init__(self, offset: int, what: str) -> None:
        self.offset = offset
        self.what = what
        super().__init__(f"{what} at byte {offset}")


def opcode_name(opcode: int) -> str:
    """Readable name of a record opcode, also for unknown ones."""
    try:
        return Opcode(opcode).name.lower()
    except ValueError:
        return f"unknown record type 0x{opcode:02x}"


class Source:
    """A log file opened for reading at checked offsets; the size is fixed when it is opened."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._file = open(path, "rb")  # noqa: SIM115 - closed by close()/__exit__
        self.size = self._file.seek(0, io.SEEK_END)

    def corrupt(self, offset: int, what: str, hint: str = DAMAGED) -> LogCorruptError:
        """The error for bad bytes at ``offset``."""
        return LogCorruptError(f"{self.path}, byte {offset}: {what}", hint=hint)

    def read_at(self, offset: int, length: int) -> bytes:
        """Exactly ``length`` bytes at ``offset``; :class:`Incomplete` if the file is shorter."""
        if offset < 0 or length < 0 or offset + length > self.size:
            raise Incomplete(offset, f"{length} bytes needed but the file ends at byte {self.size}")
        self._file.seek(offset)
        data = self._file.read(length)
        if len(data) != length:
            raise Incomplete(offset, "the file shrank while it was being read")
        return data

    def crc32(self, start: int, end: int) -> int:
        """CRC-32 of the bytes in ``[start, end)``, read in bounded blocks."""
        crc = 0
        pos = start
        while pos < end:
            step = min(end - pos, 1 << 20)
            crc = zlib.crc32(self.read_at(pos, step), crc)
            pos += step
        return crc

    def record_head(self, offset: int, limit: int) -> tuple[int, int]:
        """``(opcode, body length)`` of the record at ``offset``; its body must end by ``limit``."""
        if limit - offset < RECORD_HEAD:
            raise Incomplete(offset, "record header cut short")
        head = self.read_at(offset, RECORD_HEAD)
        opcode, length = struct.unpack("<BQ", head)
        if length > limit - offset - RECORD_HEAD:
            raise Incomplete(offset, f"{opcode_name(opcode)} record of {length} bytes runs past byte {limit}")
        return opcode, length

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> Source:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Strict(ReadDataStream):
    """A record-body stream that refuses short reads (the mcap one returns what it has)."""

    def read(self, length: int) -> bytes:
        if length < 0:
            raise EndOfFile()
        data = super().read(length) if length else b""
        if len(data) != length:
            raise EndOfFile()
        return data


def parse(src: Source, offset: int, opcode: int, body: bytes) -> Any:
    """Parse one record body with the mcap record class for ``opcode``; it must use every byte."""
    stream = _Strict(io.BytesIO(body))
    try:
        if opcode == Opcode.MESSAGE:
            if len(body) < MESSAGE_HEAD:
                raise EndOfFile()
            record = Message.read(stream, len(body))
        elif opcode in _PARSERS:
            record = _PARSERS[opcode](stream)
        else:
            raise src.corrupt(offset, f"{opcode_name(opcode)} record (not written by mHBP)", NOT_A_LOG)
    except (EndOfFile, struct.error, OverflowError):  # OverflowError: a length field past what Python can index
        raise src.corrupt(offset, f"{opcode_name(opcode)} record is cut short or has a bad length field") from None
    except UnicodeDecodeError:
        raise src.corrupt(offset, f"{opcode_name(opcode)} record holds a string that is not UTF-8") from None
    if stream.count != len(body):
        raise src.corrupt(offset, f"{opcode_name(opcode)} record has {len(body) - stream.count} unexplained bytes")
    return record


def read_record(src: Source, offset: int, limit: int) -> tuple[int, Any, int]:
    """``(opcode, parsed record, offset of the next record)`` for the record at ``offset``."""
    opcode, length = src.record_head(offset, limit)
    body = src.read_at(offset + RECORD_HEAD, length)
    return opcode, parse(src, offset, opcode, body), offset + RECORD_HEAD + length


def chunk_records(src: Source, offset: int, chunk: Chunk) -> Iterator[tuple[int, Any]]:
    """Decompress a chunk (size-capped, CRC-checked) and yield ``(opcode, record)`` of its records."""
    size = chunk.uncompressed_size
    if size > MAX_CHUNK_BYTES:
        raise src.corrupt(offset, f"chunk claims {size} uncompressed bytes (limit {MAX_CHUNK_BYTES})")
    if chunk.compression == "zstd":
        try:
            declared = zstandard.frame_content_size(chunk.data)
            if declared not in (-1, size):
                raise src.corrupt(offset, f"chunk's zstd frame declares {declared} bytes, the chunk {size}")
            data = zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=size, allow_extra_data=False)
        except zstandard.ZstdError as exc:
            raise src.corrupt(offset, f"chunk does not decompress ({exc})") from None
    elif chunk.compression == "":
        data = chunk.data
    else:
        raise src.corrupt(offset, f"chunk uses compression {chunk.compression!r} (mHBP writes zstd)")
    if len(data) != size:
        raise src.corrupt(offset, f"chunk holds {len(data)} bytes, its header says {size}")
    crc = zlib.crc32(data) if chunk.uncompressed_crc else 0  # 0 = "not computed" (MCAP spec)
    if chunk.uncompressed_crc != crc:
        raise src.corrupt(offset, f"bad CRC in chunk (stored 0x{chunk.uncompressed_crc:08x}, computed 0x{crc:08x})")
    pos = 0
    while pos < size:
        if size - pos < RECORD_HEAD:
            raise src.corrupt(offset, f"chunk ends inside a record header (inner byte {pos})")
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if length > size - pos - RECORD_HEAD:
            raise src.corrupt(offset, f"{opcode_name(opcode)} record at inner byte {pos} runs past the chunk's end")
        if opcode not in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
            raise src.corrupt(offset, f"chunk holds a {opcode_name(opcode)} record at inner byte {pos}")
        start = pos + RECORD_HEAD
        if opcode == Opcode.MESSAGE and length >= MESSAGE_HEAD:  # the hot path: unpacked directly
            channel_id, sequence, log_time, publish_time = _MESSAGE.unpack_from(data, start)
            message_data = data[start + MESSAGE_HEAD : start + length]
            yield opcode, Message(channel_id, log_time, message_data, publish_time, sequence)
        else:
            yield opcode, parse(src, offset, opcode, data[start : start + length])
        pos = start + length
