"""The log writer: one MCAP file per run, deterministic and crash-safe.

Layout of a log (all settings fixed in :mod:`recorders._format`):

* MCAP header with profile ``mhbp`` and library ``mhbp-recorder/2``;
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

**The chunk builder.** The writer packs its records itself (:mod:`recorders._records`), with no
record object per message: each event is encoded by msgspec straight into the open chunk (a
``bytearray``) behind a placeholder for its message header, which one ``struct`` call fills in; the
message index keeps two integers per message. The bytes are exactly those of the ``mcap`` package's
``Writer`` for the same calls (chunk size, zstd, data and summary CRCs, every index; see
``tests/recorders/test_log_bytes.py``), so logs written before this builder are re-written
byte-identical.

**The journal.** Between chunk closes, :meth:`LogWriter.sync` hands the open chunk's new records
to the OS without closing the chunk: they are appended, uncompressed and as the chunk holds them,
to the side file ``LOG.journal`` (:func:`journal_path`), which is emptied whenever a chunk
reaches the log and deleted when the log is finished. Each journal is bound to its log (run id,
header hash, the offset and CRC of the log bytes it continues) and each record carries a CRC
(format: :mod:`recorders._journal`), so a reader of a truncated log takes the journal's events only
when they provably continue that log. A sync makes events durable — the live graph applies only
those (:attr:`LogWriter.durable`) — without changing a byte of the log: the log's bytes never
depend on when anyone synced.

**Failures.** The files are written unbuffered (:mod:`recorders.files`): a write that returned has
handed its bytes to the OS, and :attr:`LogWriter.durable` counts exactly the events such writes
carried (in whole chunks, or in whole journal records that continue them). The first ``OSError``
(a full disk) is raised as it is and stops the writer: every later write, flush or sync raises a
:class:`~mhbp.errors.LogError` naming it, and :meth:`LogWriter.close` or :meth:`LogWriter.abandon`
leaves what is on disk, which reads back as a truncated log holding exactly the durable events.
"""

from __future__ import annotations

import math
import operator
import struct
import zlib
from pathlib import Path
from types import TracebackType

import zstandard
from mcap.opcode import Opcode

from mhbp.errors import LogError
from recorders import _codec, _journal, files
from recorders import _format as fmt
from recorders import _records as rec
from recorders.events import (
    EVENT_TYPES,
    MAX_DEPTH,
    MAX_STRING,
    Event,
    RunEnded,
    RunStarted,
    check_encoded,
    encode,
    to_dict,
)
from recorders.schema import schema_bytes, schema_name

_MAX_U64 = 2**64 - 1
_MAX_SEQUENCE = 2**32 - 1
_MESSAGE = struct.Struct("<QHIQQ")
"""A message record's head after its opcode: length, channel id, sequence, log time, publish time."""
_HEAD = 1 + _MESSAGE.size
_PLACEHOLDER = bytes([Opcode.MESSAGE]) + bytes(_MESSAGE.size)
_pack_message = _MESSAGE.pack_into
_encode_into = _codec.ENCODER.encode_into
_SCAN = bytes.maketrans(b"123456789{", b"000000000[")
"""Every digit becomes ``0`` and every ``{`` a ``[``: one ``count`` gives the nesting bound, one search
the long digit runs (see :meth:`LogWriter.write`)."""
_DIGIT_RUN = b"0" * 19
"""Nineteen digits in a row: the shortest literal that can leave the int64 range."""
_COMMA = ord(",")

journal_path = fmt.journal_path


class _Kind:
    """An event class as the writer knows it: its channel, the head of its messages, and the
    message index of the open chunk (log time, offset, log time, offset …)."""

    __slots__ = ("channel", "version", "head", "entries", "nones", "deep")

    def __init__(self, channel: int, cls: type[Event]) -> None:
        self.channel = channel
        self.version = cls.VERSION
        self.head = _PLACEHOLDER + b'{"v":%d' % cls.VERSION
        """Zeros for the message head, then the payload's version key (its comma comes later)."""
        self.entries: list[int] = []
        self.nones = operator.attrgetter("t_ns", *_codec.none_fields(cls))
        """The event's ``t_ns`` (never None) and every field that may be None: a None writes one ``null``."""
        depth = _codec.static_depth(cls)
        self.deep = depth is None or depth > MAX_DEPTH
        """Whether the type hints allow nesting past the bound (else the bytes need no count)."""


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
        journal: bool = True,
    ) -> None:
        """Create (or replace) ``path`` and write the run header as event 0.

        ``metadata``: extra MCAP metadata records (name → string map) written after the
        header's copy, e.g. the note ``mhbp log recover`` leaves. ``chunk_size``: uncompressed bytes
        after which a chunk closes (recorded in the ``mhbp.writer`` metadata; tests use small ones).
        ``journal=False`` writes no journal (a rewrite that is renamed into place only when
        complete needs none): :meth:`sync` then makes nothing durable before its chunk closes.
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
        self._chunk_size = chunk_size
        self._kinds: dict[type[Event], _Kind] = {}
        self._channels: dict[str, int] = {}
        """Event kind → channel id."""
        self._schema_records: list[bytes] = []
        self._channel_records: list[bytes] = []
        self._chunk = bytearray()
        self._order: list[_Kind] = []
        """Kinds with messages in the open chunk, in the order of their first message there."""
        self._chunk_first = 0
        """Index of the first event of the open chunk."""
        self._chunk_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._totals: dict[int, int] = {}
        """Channel id → messages in closed chunks, in the order of each channel's first message."""
        self._count = 0
        self._last_t = 0
        self._first_t = 0
        self._unsynced_t: int | None = None
        """``t_ns`` of the first event not yet handed to the OS."""
        self._durable = 0
        self._pos = 0
        """Bytes of the log handed to the OS."""
        self._crc = 0
        """CRC-32 of those bytes (the data section CRC while it is being written)."""
        self._synced = 0
        """Bytes of the open chunk in the journal."""
        self._journal_size = 0
        self._stopped: str | None = None
        """Why the writer takes no more events: None while it is open."""
        self._failure: OSError | None = None
        self._zstd = zstandard.ZstdCompressor()  # the settings of zstandard.compress, which mcap's writer calls
        self._run_id = header.run_id
        self._header_sha = _journal.header_hash(encode(header))  # encode() refuses a bad header before any file exists
        header_copy = fmt.header_to_metadata(header, to_dict(header))
        self._journal_path = journal_path(self.path) if journal else None
        self._fd = files.create(self.path)  # an OSError (a full disk, a read-only folder) is raised as it is
        self._journal_fd = -1
        try:
            if self._journal_path is not None:
                self._journal_fd = files.create(self._journal_path)
            preamble = bytearray(rec.MAGIC + rec.header(fmt.PROFILE, fmt.LIBRARY))
            records = [(fmt.HEADER_METADATA, header_copy), (fmt.WRITER_METADATA, fmt.writer_metadata(self._flush_ns, chunk_size))]
            records += [(name, dict(sorted(values.items()))) for name, values in sorted((metadata or {}).items())]
            for name, values in records:
                record = rec.metadata(name, values)
                self._metadata_indexes.append(rec.metadata_index(len(preamble), len(record), name))
                preamble += record
            self._write_log(preamble)
            self._first_t = header.t_ns
            self._kind(header)
            self.write(header)
            del self._kinds[RunStarted]  # so that write() meets a second header on its slow path, and refuses it
            self.flush()
        except BaseException:
            self._stopped = "it could not be started"
            self._close_files()
            self.path.unlink(missing_ok=True)
            if self._journal_path is not None:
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
        kind = self._kinds.get(event.__class__)
        if kind is None or kind.version != event.VERSION or self._stopped is not None:
            if self._stopped is not None:
                raise self._unwritable(f"write {type(event).__name__}")
            if isinstance(event, RunStarted):
                raise LogError(f"{self.path}: a log has one RunStarted header (index 0); refusing a second one")
            kind = self._kind(event)
        # the hot path: encode the event into the open chunk as message ``count``
        t_ns = event.t_ns
        if t_ns.__class__ is not int or not self._last_t <= t_ns <= _MAX_U64:
            raise self._bad_time(event)
        index = self._count
        if index > _MAX_SEQUENCE:
            raise LogError(f"{self.path}: more than {_MAX_SEQUENCE + 1} events do not fit in one log")
        if self._unsynced_t is not None and t_ns - self._unsynced_t >= self._flush_ns:
            self.sync()
        if not kind.channel:
            self._register(kind, event)
        chunk = self._chunk
        start = len(chunk)
        chunk += kind.head
        brace = len(chunk)
        try:
            _encode_into(event, chunk, -1)
        except BaseException:
            del chunk[start:]
            raise
        end = len(chunk)
        chunk[brace] = _COMMA  # {"v":N{"t_ns":… → {"v":N,"t_ns":…
        data = start + _HEAD
        # Necessary conditions of every bound encode() checks, at C speed; only bytes that meet one
        # are checked in full (a long string or payload, deep nesting, a long digit run, or a null
        # that is not one of the event's own None fields, so maybe a NaN or infinity).
        scan = chunk[data:end].translate(_SCAN)  # (find() is faster than ``in`` here)
        if (end - data > MAX_STRING or (kind.deep and scan.count(b"[") > MAX_DEPTH) or scan.find(_DIGIT_RUN) >= 0
                or (scan.find(b"null") >= 0 and scan.count(b"null") != kind.nones(event).count(None))):
            try:
                check_encoded(event, bytes(chunk[data:end]))
                if end - data > fmt.MAX_EVENT_BYTES:
                    raise LogError(f"{event.KIND} event {index} encodes to {end - data} bytes (limit {fmt.MAX_EVENT_BYTES})")
            except BaseException:
                del chunk[start:]
                raise
        _pack_message(chunk, start + 1, end - start - 9, kind.channel, index, t_ns, t_ns)
        entries = kind.entries
        if not entries:
            self._order.append(kind)
        entries.append(t_ns)
        entries.append(start)
        self._count = index + 1
        self._last_t = t_ns
        if end > self._chunk_size:
            self._close_chunk()
        elif self._unsynced_t is None:
            self._unsynced_t = t_ns
        return index

    def advance(self, t_ns: int) -> None:
        """Tell the writer simulation time has reached ``t_ns`` with no event: syncs stale events."""
        if self._unsynced_t is not None and t_ns - self._unsynced_t >= self._flush_ns:
            self.sync()

    def flush(self) -> None:
        """Close the open chunk now and hand it to the OS."""
        if self._stopped is not None:
            if self._failure is not None:
                raise self._unwritable("flush")
            return
        if self._order:
            self._close_chunk()

    def sync(self) -> None:
        """Hand every event written so far to the OS without closing the chunk (see the journal above).

        Cheap (one unbuffered append of the open chunk's new records) and byte-neutral: the log
        is the same whether or not, and however often, this is called."""
        self._unsynced_t = None
        if self._stopped is not None:
            if self._failure is not None:
                raise self._unwritable("sync")
            return
        chunk = self._chunk
        if self._journal_fd < 0:  # no journal: only closed chunks make events durable
            return
        if self._synced == len(chunk):
            self._durable = self._count
            return
        payload = chunk[self._synced :]
        record = _journal.FRAME.pack(len(payload), zlib.crc32(payload)) + payload
        if not self._journal_size:  # the first record after a chunk close starts the journal again
            record = _journal.head(self._pos, self._crc, self._chunk_first, self._header_sha, self._run_id) + record
        try:
            files.write(self._journal_fd, record)
        except OSError as exc:
            raise self._fail(exc) from None
        self._journal_size += len(record)
        self._synced = len(chunk)
        self._durable = self._count

    def close(self, ended: RunEnded | None = None) -> None:
        """Append ``ended`` if given, write the index and footer, fsync and close. Idempotent; after a
        failed write it only closes the files (that failure was raised where it happened)."""
        if self._stopped is not None:
            self._close_files()  # after a failure: that failure was raised where it happened
            return
        finished = False
        try:
            if ended is not None:
                if not isinstance(ended, RunEnded):
                    raise LogError(f"close() takes a RunEnded event, got {type(ended).__name__}")
                self.write(ended)
            if self._order:
                self._close_chunk()
            self._write_log(self._summary())
            try:
                files.fsync(self._fd)
            except OSError as exc:
                raise self._fail(exc) from None
            finished = True
        finally:
            if self._stopped is None:
                self._stopped = "it is closed"
            self._close_files()
            if finished and self._journal_path is not None:  # the log is complete: the journal has nothing it lacks
                self._journal_path.unlink(missing_ok=True)

    def abandon(self) -> None:
        """Close the files without finishing the log (after a write failed, e.g. a full disk): what
        reached the disk (the whole chunks and the journal) stays readable as a truncated log.
        Idempotent; never raises ``OSError``."""
        if self._stopped is None:
            self._stopped = "it was abandoned"
        self._close_files()  # the journal stays on disk: it holds the synced events after the last chunk

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._failure is not None:
            self.abandon()  # the failure is already on its way (or was reported)
        else:
            self.close()

    # ------------------------------------------------------------------ internals

    def _kind(self, event: Event) -> _Kind:
        """The writer's record of ``event``'s class (registered in the log with its first event)."""
        cls = type(event)
        if EVENT_TYPES.get(cls.KIND) is not cls:
            raise LogError(f"{cls.__name__} is not a registered event type (recorders.events.EVENT_TYPES)")
        kind = self._kinds.get(cls)
        if kind is None:
            kind = self._kinds[cls] = _Kind(self._channels.get(cls.KIND, 0), cls)
        elif kind.version != cls.VERSION:  # a class whose version changed (tests): the same channel
            kind.version, kind.head = cls.VERSION, _PLACEHOLDER + b'{"v":%d' % cls.VERSION
        return kind

    def _register(self, kind: _Kind, event: Event) -> None:
        """Schema and channel of a kind's first event, in the open chunk (which either may close)."""
        data = encode(event)  # all its checks before the log changes
        if len(data) > fmt.MAX_EVENT_BYTES:
            raise LogError(f"{event.KIND} event {self._count} encodes to {len(data)} bytes (limit {fmt.MAX_EVENT_BYTES})")
        cls = type(event)
        schema_id = len(self._schema_records) + 1
        schema = rec.schema(schema_id, schema_name(cls), fmt.SCHEMA_ENCODING, schema_bytes(cls))
        channel_id = len(self._channel_records) + 1
        channel = rec.channel(channel_id, schema_id, cls.TOPIC, fmt.MESSAGE_ENCODING, fmt.channel_metadata(cls))
        self._schema_records.append(schema)
        self._channel_records.append(channel)
        self._channels[cls.KIND] = kind.channel = channel_id
        for record in (schema, channel):  # mcap's writer may close a full chunk after either record
            self._chunk += record
            if len(self._chunk) > self._chunk_size and self._order:
                self._close_chunk()

    def _close_chunk(self) -> None:
        """Compress the open chunk and hand it, then its message index, to the OS."""
        chunk = self._chunk
        compressed = self._zstd.compress(chunk)
        start_t = self._order[0].entries[0]
        offset = self._pos
        record = rec.chunk_head(start_t, self._last_t, len(chunk), zlib.crc32(chunk), len(compressed)) + compressed
        self._write_log(record)
        self._durable = self._count  # a whole chunk: its events read back (the index is not needed for that)
        indexes = []
        offsets = []
        at = self._pos
        for kind in self._order:
            index = rec.message_index(kind.channel, kind.entries)
            offsets.append((kind.channel, at))
            at += len(index)
            indexes.append(index)
        self._write_log(b"".join(indexes))
        self._chunk_indexes.append(rec.chunk_index(start_t, self._last_t, offset, len(record), offsets,
                                                   at - offset - len(record), len(compressed), len(chunk)))
        totals = self._totals
        for kind in self._order:
            totals[kind.channel] = totals.get(kind.channel, 0) + len(kind.entries) // 2
            kind.entries.clear()
        self._order.clear()
        chunk.clear()
        self._chunk_first = self._count
        self._synced = 0
        self._unsynced_t = None
        if self._journal_size:  # its events are in the log now: the journal starts again, empty
            try:
                files.rewind(self._journal_fd)
            except OSError as exc:
                raise self._fail(exc) from None
            self._journal_size = 0

    def _summary(self) -> bytes:
        """The data-end record, the summary, the footer and the closing magic (as mcap's writer lays them out)."""
        end = rec.data_end(self._crc)
        summary_start = self._pos + len(end)
        groups = [
            (Opcode.SCHEMA, b"".join(self._schema_records)),
            (Opcode.CHANNEL, b"".join(self._channel_records)),
            (Opcode.STATISTICS, rec.statistics(
                self._count, len(self._schema_records), len(self._channel_records), len(self._metadata_indexes),
                len(self._chunk_indexes), self._first_t, self._last_t, self._totals)),
            (Opcode.CHUNK_INDEX, b"".join(self._chunk_indexes)),
            (Opcode.ATTACHMENT_INDEX, b""),
            (Opcode.METADATA_INDEX, b"".join(self._metadata_indexes)),
        ]
        summary = bytearray()
        offsets = []
        for opcode, group in groups:
            offsets.append(rec.summary_offset(opcode, summary_start + len(summary), len(group)))
            summary += group
        offsets_start = summary_start + len(summary)
        summary += b"".join(offsets)
        return end + summary + rec.footer(summary_start, offsets_start, summary) + rec.MAGIC

    def _write_log(self, data: bytes | bytearray) -> None:
        try:
            files.write(self._fd, data)
        except OSError as exc:
            raise self._fail(exc) from None
        self._pos += len(data)
        self._crc = zlib.crc32(data, self._crc)

    def _fail(self, exc: OSError) -> OSError:
        """Stop the writer after ``exc``; returns it, to be raised as it is."""
        if self._failure is None:
            self._failure = exc
        if self._stopped is None:
            self._stopped = "a write failed"
        return exc

    def _unwritable(self, action: str) -> LogError:
        if self._failure is not None:
            reason = self._failure.strerror or str(self._failure)
            return LogError(
                f"{self.path}: the log takes no more after a failed write ({reason}); cannot {action}",
                hint=f"what reached the disk reads back as a truncated log of {self._durable} events",
            )
        return LogError(f"{self.path}: the log is closed; cannot {action}")

    def _bad_time(self, event: Event) -> LogError:
        t_ns = event.t_ns
        if isinstance(t_ns, bool) or not isinstance(t_ns, int) or not 0 <= t_ns <= _MAX_U64:
            return LogError(f"{event.KIND} event {self._count}: t_ns must be a non-negative integer, got {t_ns!r}")
        return LogError(
            f"{event.KIND} event {self._count} at t_ns={t_ns} is earlier than the previous event "
            f"(t_ns={self._last_t}); events must be written in simulation-time order"
        )

    def _close_files(self) -> None:
        for name in ("_fd", "_journal_fd"):
            fd = getattr(self, name, -1)
            if fd >= 0:
                setattr(self, name, -1)
                try:
                    files.close(fd)
                except OSError:
                    pass

