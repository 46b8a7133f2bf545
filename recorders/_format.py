"""What makes an MCAP file an mHBP log: fixed writer settings and the run-header metadata."""

from __future__ import annotations

import json
import typing
from pathlib import Path
from typing import Any

from mcap.writer import CompressionType

from mhbp.errors import LogCorruptError, LogError
from recorders.events import TOPIC_KINDS, Event, RunStarted, from_dict

PROFILE = "mhbp"
"""MCAP header profile of every mHBP log."""
LIBRARY = "mhbp-recorder/2"
"""MCAP header library string: fixed (the mcap default carries its own version) so bytes are stable."""
CHUNK_SIZE = 1024 * 1024
"""Uncompressed bytes after which the mcap writer closes a chunk (chunks close by size only)."""
COMPRESSION = CompressionType.ZSTD
COMPRESSION_NAME = "zstd"
MESSAGE_ENCODING = "json"
SCHEMA_ENCODING = "jsonschema"
MAX_EVENT_BYTES = 16 * 1024 * 1024
"""Largest encoded event the writer accepts (keeps every chunk under the reader's cap)."""

HEADER_METADATA = "mhbp.run_header"
"""MCAP metadata record holding a copy of the run header (one string per field)."""
WRITER_METADATA = "mhbp.writer"
"""MCAP metadata record holding the writer settings that shape the bytes."""
RECOVERY_METADATA = "mhbp.recovery"
"""MCAP metadata record that ``mhbp log recover`` adds: what the truncated input was."""

JOURNAL_SUFFIX = ".journal"
"""Suffix of the side file holding the open chunk's records while a log is written."""


def journal_path(path: Path) -> Path:
    """The journal of the log at ``path``: ``LOG`` + ``.journal`` (see :mod:`recorders.writer`)."""
    path = Path(path)
    return path.with_name(path.name + JOURNAL_SUFFIX)


def channel_metadata(cls: type[Event]) -> dict[str, str]:
    """Metadata of an event kind's channel: its kind and schema version."""
    return {"kind": cls.KIND, "version": str(cls.VERSION)}


def channel_kind(topic: str, metadata: dict[str, str]) -> str:
    """The event kind of a channel: from its metadata, else from its topic (may be unknown)."""
    return metadata.get("kind") or TOPIC_KINDS.get(topic, topic)


def writer_metadata(flush_ns: int, chunk_size: int = CHUNK_SIZE) -> dict[str, str]:
    """The ``mhbp.writer`` metadata: settings a rewrite (recovery) needs to chunk the same way."""
    return {
        "chunk_size": str(chunk_size),
        "compression": COMPRESSION_NAME,
        "flush_ns": str(flush_ns),
        "library": LIBRARY,
    }


def header_to_metadata(header: RunStarted, payload: dict[str, Any]) -> dict[str, str]:
    """The run header as MCAP metadata: string fields as they are, the others as canonical JSON."""
    hints = typing.get_type_hints(RunStarted)
    out = {}
    for name, value in sorted(payload.items()):
        if hints.get(name) is str:
            out[name] = value
        else:
            out[name] = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return out


def header_from_metadata(data: dict[str, str], where: str) -> RunStarted:
    """Inverse of :func:`header_to_metadata`; a malformed copy is a :class:`LogCorruptError`."""
    hints = typing.get_type_hints(RunStarted)
    payload: dict[str, Any] = {}
    try:
        for name, text in data.items():
            payload[name] = text if hints.get(name) is str else json.loads(text)
        event = from_dict(RunStarted.KIND, payload)
    except (ValueError, RecursionError, LogError) as exc:
        raise LogCorruptError(f"{where}: the '{HEADER_METADATA}' metadata is not a valid run header: {exc}") from None
    assert isinstance(event, RunStarted)
    return event
