"""MCAP records as the log writer packs them: each one ``struct`` call, no record objects
(private to ``recorders``).

The layouts are the MCAP specification's (opcode, u64 body length, body; strings and byte arrays
u32-length-prefixed, maps as a u32 byte length then their entries) and the field order is the one
the ``mcap`` package writes, so a log is byte for byte what ``mcap.writer.Writer`` makes of the same
calls (``tests/recorders/test_log_bytes.py`` holds the two side by side). The hot records (message,
message index) are packed in :mod:`recorders.writer` itself.
"""

from __future__ import annotations

import struct
import zlib

from mcap.opcode import Opcode

MAGIC = b"\x89MCAP0\r\n"
_HEAD = struct.Struct("<BQ")
_U32 = struct.Struct("<I")
CHUNK_HEAD = struct.Struct("<BQQQQII4sQ")
"""Opcode, length, message start and end time, uncompressed size and CRC, ``"zstd"``, data length."""
CHUNK_FIXED = CHUNK_HEAD.size - _HEAD.size
"""Body bytes of a zstd chunk record before its compressed data."""


def _string(text: str) -> bytes:
    data = text.encode()
    return _U32.pack(len(data)) + data


def _map(values: dict[str, str]) -> bytes:
    body = b"".join(_string(k) + _string(v) for k, v in values.items())
    return _U32.pack(len(body)) + body


def _record(opcode: int, body: bytes) -> bytes:
    return _HEAD.pack(opcode, len(body)) + body


def header(profile: str, library: str) -> bytes:
    return _record(Opcode.HEADER, _string(profile) + _string(library))


def metadata(name: str, values: dict[str, str]) -> bytes:
    return _record(Opcode.METADATA, _string(name) + _map(values))


def schema(schema_id: int, name: str, encoding: str, data: bytes) -> bytes:
    return _record(Opcode.SCHEMA, struct.pack("<H", schema_id) + _string(name) + _string(encoding)
                   + _U32.pack(len(data)) + data)


def channel(channel_id: int, schema_id: int, topic: str, encoding: str, values: dict[str, str]) -> bytes:
    return _record(Opcode.CHANNEL, struct.pack("<HH", channel_id, schema_id) + _string(topic) + _string(encoding)
                   + _map(values))


def chunk_head(start: int, end: int, size: int, crc: int, compressed: int) -> bytes:
    """The bytes of a zstd chunk record before its ``compressed`` bytes of data."""
    return CHUNK_HEAD.pack(Opcode.CHUNK, CHUNK_FIXED + compressed, start, end, size, crc, 4, b"zstd", compressed)


def message_index(channel_id: int, entries: list[int]) -> bytes:
    """``entries``: log time, offset in the chunk, log time, offset … of the channel's messages."""
    n = len(entries)
    return struct.pack(f"<BQHI{n}Q", Opcode.MESSAGE_INDEX, 6 + 8 * n, channel_id, 8 * n, *entries)


def chunk_index(start: int, end: int, offset: int, length: int, index_offsets: list[tuple[int, int]],
                index_length: int, compressed: int, size: int) -> bytes:
    offsets = b"".join(struct.pack("<HQ", c, o) for c, o in index_offsets)
    body = (struct.pack("<QQQQI", start, end, offset, length, len(offsets)) + offsets
            + struct.pack("<Q", index_length) + _string("zstd") + struct.pack("<QQ", compressed, size))
    return _record(Opcode.CHUNK_INDEX, body)


def statistics(messages: int, schemas: int, channels: int, metadata_count: int, chunks: int, start: int,
               end: int, counts: dict[int, int]) -> bytes:
    per_channel = b"".join(struct.pack("<HQ", c, n) for c, n in counts.items())
    body = struct.pack("<QHIIIIQQI", messages, schemas, channels, 0, metadata_count, chunks, start, end,
                       len(per_channel)) + per_channel
    return _record(Opcode.STATISTICS, body)


def metadata_index(offset: int, length: int, name: str) -> bytes:
    return _record(Opcode.METADATA_INDEX, struct.pack("<QQ", offset, length) + _string(name))


def summary_offset(opcode: int, start: int, length: int) -> bytes:
    return _record(Opcode.SUMMARY_OFFSET, struct.pack("<BQQ", opcode, start, length))


def data_end(crc: int) -> bytes:
    return _record(Opcode.DATA_END, _U32.pack(crc))


def footer(summary_start: int, offsets_start: int, summary: bytes) -> bytes:
    """The footer after ``summary``; its CRC covers the summary and the footer's own fields."""
    fields = _HEAD.pack(Opcode.FOOTER, 20) + struct.pack("<QQ", summary_start, offsets_start)
    return fields + _U32.pack(zlib.crc32(fields, zlib.crc32(summary)))
