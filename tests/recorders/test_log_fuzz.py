"""Damaged logs give one clear mHBP error naming the byte offset: never a traceback, a hang or a huge
allocation. A seeded fuzz run (bounded: 300 mutants of a small log) plus targeted damage."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from mhbp.errors import LogCorruptError, LogError, MhbpError
from tests.factories.samples import one_of_each, sample_header, sample_run
from recorders.reader import open_log, read_events
from recorders.recovery import recover
from recorders.writer import LogWriter

CASES = 300


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> tuple[bytes, list]:
    path = tmp_path_factory.mktemp("fuzz") / "base.mcap"
    header = sample_header()
    events = [header, *sample_run(6, np.random.default_rng(9)), *one_of_each(7_000_000_000)]
    with LogWriter(path, header, chunk_size=4096) as writer:  # small chunks: many to damage
        for event in events[1:-1]:
            writer.write(event)
        writer.close(events[-1])
    return path.read_bytes(), events


def _record_starts(data: bytes) -> list[int]:
    """Offsets of the top-level records, walked with nothing but the MCAP framing."""
    starts, pos = [], 8
    while pos < len(data) - 8:
        starts.append(pos)
        pos += 9 + struct.unpack_from("<Q", data, pos + 1)[0]
    return starts


def _chunk_offsets(path: Path) -> list[int]:
    with path.open("rb") as f:
        return sorted(c.chunk_start_offset for c in make_reader(f).get_summary().chunk_indexes)


def _mutate(data: bytes, rng: np.random.Generator, starts: list[int]) -> bytes:
    out = bytearray(data)
    how = int(rng.integers(6))
    if how in (0, 2):  # flip a few bits
        for _ in range(int(rng.integers(1, 4))):
            out[int(rng.integers(len(out)))] ^= 1 << int(rng.integers(8))
    if how in (1, 2):  # cut the file short
        out = out[: int(rng.integers(len(out)))]
    if how == 3:  # an absurd (or merely wrong) record length
        at = starts[int(rng.integers(len(starts)))] + 1
        length = int(rng.choice([2**63, 2**40, len(data) * 2, int(rng.integers(0, 64))]))
        out[at : at + 8] = struct.pack("<Q", length)
    if how == 4:  # a span of garbage
        at = int(rng.integers(len(out)))
        out[at : at + 64] = rng.bytes(64)
    if how == 5:  # garbage after a valid magic
        out = out[:8] + bytearray(rng.bytes(int(rng.integers(0, 4096))))
    return bytes(out)


def test_fuzzed_logs_give_only_clear_errors_or_a_correct_prefix(log: tuple[bytes, list], tmp_path: Path) -> None:
    data, events = log
    starts = _record_starts(data)
    rng = np.random.default_rng(20261213)
    outcomes = {"error": 0, "prefix": 0, "whole": 0}
    path = tmp_path / "mutant.mcap"
    for case in range(CASES):
        mutant = _mutate(data, rng, starts)
        path.write_bytes(mutant)
        try:
            got, status = read_events(path)
        except MhbpError as exc:
            assert isinstance(exc, LogError), f"case {case}: {type(exc).__name__}: {exc}"
            if isinstance(exc, LogCorruptError):
                assert "byte " in str(exc), f"case {case}: no offset in: {exc}"
            outcomes["error"] += 1
            continue
        # whatever was read is exactly what was written, in order
        assert got == events[: len(got)], f"case {case}: events differ from what was written"
        assert status.count == len(got)
        if status.complete:
            assert got == events, f"case {case}: a complete read lost events"
            outcomes["whole"] += 1
        else:
            outcomes["prefix"] += 1
    # the mutations exercised both refusal and truncated reading
    assert outcomes["error"] > CASES // 4 and outcomes["prefix"] > CASES // 10, outcomes


def test_a_bad_chunk_crc_is_named_with_the_chunk_offset(log: tuple[bytes, list], tmp_path: Path) -> None:
    data, _ = log
    base = tmp_path / "base.mcap"
    base.write_bytes(data)
    chunk = _chunk_offsets(base)[1]
    crc_at = chunk + 9 + 8 + 8 + 8  # opcode+length, start time, end time, uncompressed size
    for complete in (True, False):
        bad = bytearray(data if complete else data[: len(data) - 100])
        bad[crc_at] ^= 0xFF
        path = tmp_path / f"crc-{complete}.mcap"
        path.write_bytes(bytes(bad))
        with pytest.raises(LogCorruptError, match=rf"byte {chunk}: bad CRC in chunk"):
            read_events(path)


def test_an_absurd_chunk_length_is_refused_without_allocating(log: tuple[bytes, list], tmp_path: Path) -> None:
    data, events = log
    base = tmp_path / "base.mcap"
    base.write_bytes(data)
    chunks = _chunk_offsets(base)
    third = chunks[2]
    bad = bytearray(data)
    bad[third + 1 : third + 9] = struct.pack("<Q", 2**62)
    complete = tmp_path / "long.mcap"
    complete.write_bytes(bytes(bad))
    with pytest.raises(LogCorruptError, match=rf"byte {third}: "):
        read_events(complete)
    # without a footer the same bytes read as a file cut inside the third chunk
    cut = tmp_path / "long-cut.mcap"
    cut.write_bytes(bytes(bad[:-8]))
    kept, status = read_events(cut)
    assert not status.complete and f"inside a record at byte {third}" in status.message
    assert kept == events[: len(kept)] and len(kept) == status.count > 1


def test_a_huge_uncompressed_size_claim_is_refused(log: tuple[bytes, list], tmp_path: Path) -> None:
    data, _ = log
    base = tmp_path / "base.mcap"
    base.write_bytes(data)
    chunk = _chunk_offsets(base)[0]
    bad = bytearray(data[:-8])  # no footer: nothing else checks the bytes first
    bad[chunk + 9 + 16 : chunk + 9 + 24] = struct.pack("<Q", 2**40)
    path = tmp_path / "huge.mcap"
    path.write_bytes(bytes(bad))
    with pytest.raises(LogCorruptError, match=rf"byte {chunk}: chunk claims {2**40} uncompressed bytes"):
        read_events(path)


@pytest.mark.parametrize(
    "content, expected",
    [
        (b"", "ends inside the MCAP magic"),
        (b"\x89MC", "ends inside the MCAP magic"),
        (b"PK\x03\x04 a zip file, not a log", "byte 0: bad magic"),
        (b"\x89MCAP0\r\n", "ends inside the MCAP header record"),
    ],
)
def test_short_or_foreign_files_are_refused(tmp_path: Path, content: bytes, expected: str) -> None:
    path = tmp_path / "x.mcap"
    path.write_bytes(content)
    with pytest.raises(LogCorruptError, match=expected):
        open_log(path)


def test_salvage_keeps_the_chunks_before_damage(log: tuple[bytes, list], tmp_path: Path) -> None:
    data, events = log
    base = tmp_path / "base.mcap"
    base.write_bytes(data)
    chunk = _chunk_offsets(base)[3]
    bad = bytearray(data)
    bad[chunk + 9 + 24] ^= 0x01  # its CRC: the normal reader refuses the file
    damaged = tmp_path / "damaged.mcap"
    damaged.write_bytes(bytes(bad))
    with pytest.raises(LogCorruptError):
        read_events(damaged)
    before, after = recover(damaged, tmp_path / "saved.mcap")
    saved, status = read_events(tmp_path / "saved.mcap")
    assert status.complete and not before.complete and "reading stopped at damage" in before.message
    assert 1 < len(saved) < len(events) and saved == events[: len(saved)]
