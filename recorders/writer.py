"""The log writer: one MCAP file per run, deterministic and crash-safe.

Layout of a log (all settings fixed in :mod:`recorders._format`):

* MCAP header with profile ``mhbp`` and library ``mhbp-recorder/1``;
* metadata ``mhbp.run_header`` (a copy of the header event) and ``mhbp.writer``;
* one channel per event kind (topic = the class's ``TOPIC``, message encoding ``json``),
  its JSON Schema registered once, when the kind is first written;
* messages with ``log_time = publish_time = t_ns`` and ``sequence`` = event index, the
  run header (index 0) first, in zstd-compressed chunks.

Chunks are closed by size (``CHUNK_SIZE`` uncompressed bytes), so compression and indexing
work on large chunks. Durability does not wait for that: as soon as the next event is
``flush_seconds`` of simulation time after the first event not yet on disk, the writer syncs
(below), so a writer killed at any instant loses at most the last ``flush_seconds`` of events.
All of this depends only on the events, never on the wall clock: same events, same bytes.

**The journal.** Between chunk closes, :meth:`LogWriter.sync` hands the open chunk's records to
the OS without closing the chunk: they are appended, uncompressed and framed as MCAP records,
to the side file ``LOG.journal`` (:func:`journal_path`), which is emptied whenever a chunk
reaches the log and deleted when the log is finished. A reader of a truncated log reads the
journal's whole records after the last whole chunk (:mod:`recorders._layout`). So a sync makes
events durable — the live graph applies only those (:attr:`LogWriter.durable`) — without
changing a byte of the log: the log's bytes never depend on when anyone synced.
"""

from __future__ import annotations

import contextlib
import math
import os
import struct
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import Channel, Schema
from mcap.writer import Writer

from mhbp.errors import LogError
from recorders import _format as fmt
from recorders.events import EVENT_TYPES, Event, RunEnded, RunStarted, encode, to_dict
from recorders.schema import schema_bytes, schema_name

_MAX_U64 = 2**64 - 1
_MAX_SEQUENCE = 2**32 - 1
_MESSAGE_HEAD = struct.Struct("<BQHIQQ")
"""A journal message record: opcode, length, channel id, sequence, log time, publish time."""

journal_path = fmt.journal_path


class LogWriter:
    """Writes the events of one run to an MCAP file; use as a context manager."""

    def __init__(
        self,
        path: Path,
        header: RunStarted,
        *,
        flush_seconds: float = 1.0,
        metadata: dict[str, dict[str, str]] | None = None,
        chunk_size: int = fmt.CHUNK_SIZE,
    ) -> None:
        """Create (or replace) ``path`` and write the run header as event 0.

        ``metadata``: extra MCAP metadata records (name → string map) written after the
        header's copy, e.g. the note ``mhbp log recover`` leaves. ``chunk_size``: uncompressed bytes
        after which a chunk closes (recorded in the ``mhbp.writer`` metadata; tests use small ones).
        """
        if not isinstance(header, RunStarted):
            raise LogError(f"the first event of a log must be a RunStarted header, got {type(header).__name__}")
        if isinstance(flush_seconds, bool) or not isinstance(flush_seconds, (int, float)) or not (
            math.isfinite(flush_seconds) and flush_seconds > 0
        ):
            raise LogError(f"flush_seconds must be a positive number of simulated seconds, got {flush_seconds!r}")
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or not 1024 <= chunk_size <= fmt.CHUNK_SIZE:
            raise LogError(f"chunk_size must be a whole number of bytes from 1024 to {fmt.CHUNK_SIZE}, got {chunk_size!r}")
        self.path = Path(path)
        self._flush_ns = max(1, round(flush_seconds * 1e9))
        self._channels: dict[str, int] = {}
        self._count = 0
        self._last_t = 0
        self._unsynced_t: int | None = None
        """``t_ns`` of the first event not yet handed to the OS."""
        self._closed = False
        self._durable = 0
        self._pending = bytearray()
        """Records of the open chunk not yet in the journal."""
        self._journal_dirty = False
        encode(header)  # refuses a non-finite number before any file exists
        header_copy = fmt.header_to_metadata(header, to_dict(header))
        self._journal_path = journal_path(self.path)
        try:
            self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise LogError(f"cannot create log file {self.path}: {exc.strerror or exc}") from None
        try:
            self._journal = open(self._journal_path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            self._file.close()
            self.path.unlink(missing_ok=True)
            raise LogError(f"cannot create the journal {self._journal_path}: {exc.strerror or exc}") from None
        try:
            self._stream = _Counted(self._file)
            self._mcap = Writer(
                self._stream,
                chunk_size=chunk_size,
                compression=fmt.COMPRESSION,
                enable_data_crcs=True,
            )
            self._mcap.start(profile=fmt.PROFILE, library=fmt.LIBRARY)
            self._mcap.add_metadata(fmt.HEADER_METADATA, header_copy)
            self._mcap.add_metadata(fmt.WRITER_METADATA, fmt.writer_metadata(self._flush_ns, chunk_size))
            for name, values in sorted((metadata or {}).items()):
                self._mcap.add_metadata(name, dict(sorted(values.items())))
            self._append(header)
            self.flush()
        except BaseException:
            self._closed = True
            self._file.close()
            self._journal.close()
            self.path.unlink(missing_ok=True)
            self._journal_path.unlink(missing_ok=True)
            raise

    @property
    def count(self) -> int:
        """Number of events written so far, the header included."""
        return self._count

    @property
    def durable(self) -> int:
        """Number of events handed to the OS (in closed chunks or in the journal): a kill keeps them."""
        return self._durable

    def write(self, event: Event) -> int:
        """Append one event and return its index (the header is 0).

        Events must come in simulation-time order (``t_ns`` never decreases), so the log
        order is the ``(t_ns, index)`` order every reader relies on.
        """
        if self._closed:
            raise LogError(f"{self.path}: the log is closed; cannot write {type(event).__name__}")
        if isinstance(event, RunStarted):
            raise LogError(f"{self.path}: a log has one RunStarted header (index 0); refusing a second one")
        return self._append(event)

    def advance(self, t_ns: int) -> None:
        """Tell the writer simulation time has reached ``t_ns`` with no event: syncs stale events."""
        if self._unsynced_t is not None and t_ns - self._unsynced_t >= self._flush_ns:
            self.sync()

    def flush(self) -> None:
        """Close the open chunk now and hand it to the OS (``file.flush()``, no fsync)."""
        if self._closed:
            return
        self._mcap.flush()
        self._chunk_closed()

    def sync(self) -> None:
        """Hand every event written so far to the OS without closing the chunk (see the journal above).

        Cheap (one unbuffered append of the open chunk's new records) and byte-neutral: the log
        is the same whether or not, and however often, this is called."""
        self._unsynced_t = None
        if self._closed or not self._pending:
            self._durable = self._count
            return
        self._journal.write(self._pending)  # an OSError (a full disk) is the recorder's to report
        self._journal.flush()
        self._pending.clear()
        self._journal_dirty = True
        self._durable = self._count

    def close(self, ended: RunEnded | None = None) -> None:
        """Append ``ended`` if given, write the index and footer, fsync and close. Idempotent."""
        if self._closed:
            return
        finished = False
        try:
            if ended is not None:
                if not isinstance(ended, RunEnded):
                    raise LogError(f"close() takes a RunEnded event, got {type(ended).__name__}")
                self._append(ended)
            self._mcap.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
            self._durable = self._count
            finished = True
        finally:
            self._closed = True
            self._file.close()
            with contextlib.suppress(OSError):  # its buffered bytes may not fit on a full disk
                self._journal.close()
            if finished:  # the log is complete: the journal has nothing it lacks
                self._journal_path.unlink(missing_ok=True)

    def abandon(self) -> None:
        """Close the file without finishing it (after a write failed, e.g. a full disk): what reached
        the disk (the whole chunks and the journal) stays readable as a truncated log. Idempotent;
        never raises ``OSError``."""
        self._closed = True
        with contextlib.suppress(OSError):
            self._file.close()
        with contextlib.suppress(OSError):
            self._journal.close()  # kept on disk: it holds the synced events after the last chunk

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    # ------------------------------------------------------------------ internals

    def _append(self, event: Event) -> int:
        cls = type(event)
        if EVENT_TYPES.get(cls.KIND) is not cls:
            raise LogError(f"{cls.__name__} is not a registered event type (recorders.events.EVENT_TYPES)")
        t_ns = event.t_ns
        if isinstance(t_ns, bool) or not isinstance(t_ns, int) or not 0 <= t_ns <= _MAX_U64:
            raise LogError(f"{cls.KIND} event {self._count}: t_ns must be a non-negative integer, got {t_ns!r}")
        if t_ns < self._last_t:
            raise LogError(
                f"{cls.KIND} event {self._count} at t_ns={t_ns} is earlier than the previous event "
                f"(t_ns={self._last_t}); events must be written in simulation-time order"
            )
        if self._count > _MAX_SEQUENCE:
            raise LogError(f"{self.path}: more than {_MAX_SEQUENCE + 1} events do not fit in one log")
        data = encode(event)
        if len(data) > fmt.MAX_EVENT_BYTES:
            raise LogError(
                f"{cls.KIND} event {self._count} encodes to {len(data)} bytes (limit {fmt.MAX_EVENT_BYTES})"
            )
        if self._unsynced_t is not None and t_ns - self._unsynced_t >= self._flush_ns:
            self.sync()
        channel = self._channels.get(cls.KIND)
        if channel is None:
            before = self._stream.pos
            channel = self._register(cls)
            if self._stream.pos != before:  # registering closed a full chunk (the new records in it)
                self._file.flush()
                self._chunk_closed()
        before = self._stream.pos
        index = self._count
        self._mcap.add_message(channel, log_time=t_ns, data=data, publish_time=t_ns, sequence=index)
        self._count += 1
        self._last_t = t_ns
        if self._stream.pos != before:  # the mcap writer closed a full chunk, this event in it
            self._file.flush()
            self._chunk_closed()
            return index
        self._pending += _MESSAGE_HEAD.pack(Opcode.MESSAGE, 22 + len(data), channel, index, t_ns, t_ns)
        self._pending += data
        if self._unsynced_t is None:
            self._unsynced_t = t_ns
        return index

    def _register(self, cls: type[Event]) -> int:
        """Schema and channel of a kind's first event, in the open chunk and in the journal."""
        name, encoding, schema_data = schema_name(cls), fmt.SCHEMA_ENCODING, schema_bytes(cls)
        topic, metadata = cls.TOPIC, fmt.channel_metadata(cls)
        schema = self._mcap.register_schema(name, encoding, schema_data)
        channel = self._mcap.register_channel(topic, fmt.MESSAGE_ENCODING, schema, metadata)
        self._channels[cls.KIND] = channel
        records = RecordBuilder()
        Schema(id=schema, name=name, encoding=encoding, data=schema_data).write(records)
        Channel(id=channel, topic=topic, message_encoding=fmt.MESSAGE_ENCODING, schema_id=schema,
                metadata=metadata).write(records)
        self._pending += records.end()
        return channel

    def _chunk_closed(self) -> None:
        """The open chunk reached the log (handed to the OS): the journal starts again, empty."""
        self._unsynced_t = None
        self._pending.clear()
        self._durable = self._count
        if self._journal_dirty:
            self._journal.seek(0)
            self._journal.truncate()
            self._journal_dirty = False


class _Counted:
    """The log file as the mcap writer sees it: counts the bytes written, so that a chunk the
    writer closed on its own shows as a change of :attr:`pos` (``tell()`` on the file costs a
    system call per event)."""

    def __init__(self, file: BinaryIO) -> None:
        self._file = file
        self.pos = 0

    def write(self, data: bytes) -> int:
        self.pos += len(data)
        return self._file.write(data)

    def tell(self) -> int:
        return self.pos

    def flush(self) -> None:
        self._file.flush()
