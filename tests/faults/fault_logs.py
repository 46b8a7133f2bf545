"""Damaged and foreign event logs for the fault tests, each built from a good log's bytes or
written with the real :class:`~recorders.writer.LogWriter`.

Every builder returns the path it wrote. The damage is the kind a user meets: a recorder killed
mid-write (truncated), a file that is not a log (garbage, bad magic), a flipped bit (chunk CRC,
compressed payload), a log from a newer mHBP (an event with a newer schema version, an event
kind this mHBP does not know), an empty file.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from pathlib import Path
from typing import ClassVar

import numpy as np

from tests.factories.samples import sample_header, sample_run
from recorders.events import EVENT_TYPES, TOPIC_KINDS, Event, JointStates, RunEnded, RunStarted
from recorders.reader import open_log
from recorders.writer import LogWriter

CHUNK_CRC_OFFSET = 1 + 8 + 8 + 8 + 8
"""Bytes from a chunk record's opcode to its ``uncompressed_crc`` field (opcode, length, start, end, size)."""


def write_log(path: Path, header: RunStarted, events: Iterable[Event], *, flush_seconds: float = 0.5,
              chunk_size: int = 4096) -> Path:
    """A complete log of ``header`` then ``events`` (a trailing ``RunEnded`` closes it), in small
    chunks (the writer's default 1 MiB would hold a short run in one) so damage has several to hit."""
    events = list(events)
    ended = events.pop() if events and isinstance(events[-1], RunEnded) else None
    with LogWriter(path, header, flush_seconds=flush_seconds, chunk_size=chunk_size) as writer:
        for event in events:
            writer.write(event)
        writer.close(ended)
    return path


def sample_events(run_id: str, *, seconds: float = 3.0) -> tuple[RunStarted, list[Event]]:
    """The header and events of a short babbling-like run (``RunEnded`` last)."""
    events = [*sample_run(seconds, np.random.default_rng(11)), RunEnded(int(seconds * 1e9), "completed")]
    return sample_header(run_id=run_id, seed=11), events


def sample_log(path: Path, run_id: str, *, seconds: float = 3.0) -> Path:
    """A complete, valid log of a short babbling-like run, in several chunks."""
    return write_log(path, *sample_events(run_id, seconds=seconds))


def chunk_offsets(path: Path) -> list[int]:
    """Byte offsets of a good log's chunk records."""
    return list(open_log(path)._layout.chunks)


def truncated(good: Path, out: Path) -> Path:
    """``good`` cut in the middle of its last chunk, as a killed recorder leaves it (no footer).
    A log of fewer than three chunks (a real recording is one) is first rewritten in small chunks."""
    chunks = chunk_offsets(good)
    if len(chunks) < 3:
        from recorders.reader import read_events

        events, _ = read_events(good)
        good = write_log(out.with_name(out.stem + ".chunked.mcap"), events[0], events[1:])
        chunks = chunk_offsets(good)
    assert len(chunks) >= 3, "the good log needs several chunks to be cut inside one"
    out.write_bytes(good.read_bytes()[: chunks[-1] + 20])
    return out


def flipped(good: Path, out: Path, offset: int) -> Path:
    """``good`` with the byte at ``offset`` inverted."""
    data = bytearray(good.read_bytes())
    data[offset] ^= 0xFF
    out.write_bytes(bytes(data))
    return out


def bad_magic(good: Path, out: Path) -> Path:
    return flipped(good, out, 0)


def bad_chunk_crc(good: Path, out: Path) -> Path:
    """One byte of the second chunk's stored CRC flipped."""
    return flipped(good, out, chunk_offsets(good)[1] + CHUNK_CRC_OFFSET)


def bad_payload(good: Path, out: Path) -> Path:
    """One byte in the middle of the second chunk's compressed data flipped."""
    first, second = chunk_offsets(good)[1:3]
    return flipped(good, out, (first + second) // 2 + 30)


def garbage(out: Path, size: int = 3000) -> Path:
    out.write_bytes(np.random.default_rng(5).integers(0, 256, size, dtype=np.uint8).tobytes())
    return out


def empty(out: Path) -> Path:
    out.write_bytes(b"")
    return out


def _split(events: Iterable[Event]) -> tuple[list[Event], int]:
    """The events without a trailing ``RunEnded``, and the time of the last one."""
    events = [e for e in events if not isinstance(e, RunEnded)]
    return events, events[-1].t_ns


def newer_version(out: Path, header: RunStarted, events: Iterable[Event], version: int = 99) -> Path:
    """``events`` with their ``joint_states`` replaced by one that says schema ``version``, written by
    the real writer (a newer mHBP writes every event of a kind with its one version)."""
    events, t_end = _split(events)
    events = [e for e in events if not isinstance(e, JointStates)]
    with LogWriter(out, header, flush_seconds=0.5) as writer:
        for event in events:
            writer.write(event)
        saved = JointStates.VERSION
        JointStates.VERSION = version  # the writer encodes "v" from the class
        try:
            writer.write(JointStates(t_end, {"RArmEly": 0.5}, {"RArmEly": 0.0}))
        finally:
            JointStates.VERSION = saved
        writer.close(RunEnded(t_end, "completed"))
    return out


@dataclasses.dataclass(frozen=True)
class TutorGesture(Event):
    """An event kind this mHBP does not have (as a newer mHBP might write)."""

    KIND: ClassVar[str] = "tutor_gesture"
    TOPIC: ClassVar[str] = "/mhbp/gesture"

    name: str


def unknown_kind(out: Path, header: RunStarted, events: Iterable[Event]) -> Path:
    """``events`` plus one ``tutor_gesture`` event (a kind registered only while it is written)."""
    events, t_end = _split(events)
    EVENT_TYPES[TutorGesture.KIND] = TutorGesture
    TOPIC_KINDS[TutorGesture.TOPIC] = TutorGesture.KIND
    try:
        with LogWriter(out, header, flush_seconds=0.5) as writer:
            for event in events:
                writer.write(event)
            writer.write(TutorGesture(t_end, "wave"))
            writer.close(RunEnded(t_end, "completed"))
    finally:
        del EVENT_TYPES[TutorGesture.KIND]
        del TOPIC_KINDS[TutorGesture.TOPIC]
    return out
