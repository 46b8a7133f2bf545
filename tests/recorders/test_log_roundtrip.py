"""The log writer and reader: every kind round-trips, bytes are deterministic, chunks follow sim time."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from mhbp.errors import LogError
from tests.factories.samples import one_of_each, sample_header, sample_run
from recorders.events import EVENT_TYPES, FeedbackGiven, JointStates, RunEnded
from recorders.reader import open_log, read_events
from recorders.writer import LogWriter


def _write(path: Path, seconds: float, seed: int, *, flush_seconds: float = 1.0, chunk_size: int | None = None) -> list:
    header = sample_header(seed=seed)
    events = [header, *sample_run(seconds, np.random.default_rng(seed))]
    extra = {} if chunk_size is None else {"chunk_size": chunk_size}
    with LogWriter(path, header, flush_seconds=flush_seconds, **extra) as writer:
        for event in events[1:]:
            writer.write(event)
        end = RunEnded(events[-1].t_ns, "completed")
        writer.close(end)
    return [*events, end]


def test_every_event_kind_round_trips(tmp_path: Path) -> None:
    header = sample_header()
    rest = one_of_each()
    assert {e.KIND for e in [header, *rest]} == set(EVENT_TYPES), "the sample must cover every kind"
    path = tmp_path / "all.mcap"
    with LogWriter(path, header) as writer:
        indices = [writer.write(e) for e in rest[:-1]]
        writer.close(rest[-1])
    assert indices == list(range(1, len(rest)))
    events, status = read_events(path)
    assert events == [header, *rest]
    assert [type(e) for e in events] == [type(e) for e in [header, *rest]]
    assert status.complete and status.count == len(rest) + 1
    assert status.ended == "completed"
    assert status.kinds == {kind: 1 for kind in EVENT_TYPES}
    assert status.last_t_ns == rest[-1].t_ns
    assert open_log(path).header == header


def test_same_events_give_byte_identical_files(tmp_path: Path) -> None:
    a, b, c = tmp_path / "a.mcap", tmp_path / "b.mcap", tmp_path / "c.mcap"
    _write(a, 30, seed=5)
    _write(b, 30, seed=5)
    _write(c, 30, seed=6)
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()  # the comparison above is not vacuous


def test_chunks_close_by_size_whatever_the_flush_period(tmp_path: Path) -> None:
    """Chunking depends on bytes only; ``flush_seconds`` is the journal's sync period (see the crash tests)."""
    chunks = {}
    for flush in (0.5, 2.0):
        path = tmp_path / f"f{flush}.mcap"
        events = _write(path, 20, seed=1, flush_seconds=flush)
        with path.open("rb") as f:
            summary = make_reader(f).get_summary()
        chunks[flush] = [(c.message_start_time, c.message_end_time, c.uncompressed_size) for c in summary.chunk_indexes]
        assert read_events(path)[0] == events
    assert chunks[0.5] == chunks[2.0]
    small = tmp_path / "small.mcap"
    events = _write(small, 20, seed=1, chunk_size=4096)
    with small.open("rb") as f:
        sizes = [c.uncompressed_size for c in make_reader(f).get_summary().chunk_indexes]
    assert len(sizes) > 10 and all(size <= 4096 + 4096 for size in sizes[:-1])  # one event past the limit at most
    assert read_events(small)[0] == events


def test_log_order_is_time_then_index(tmp_path: Path) -> None:
    path = tmp_path / "order.mcap"
    events = _write(path, 10, seed=2)
    with path.open("rb") as f:
        messages = [m for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    keys = [(m.log_time, m.sequence) for m in messages]
    assert keys == sorted(keys)
    assert [m.sequence for m in messages] == list(range(len(events)))
    assert [m.log_time for m in messages] == [e.t_ns for e in events]


def test_advance_closes_a_stale_chunk_so_it_is_on_disk(tmp_path: Path) -> None:
    path = tmp_path / "adv.mcap"
    writer = LogWriter(path, sample_header())
    writer.write(FeedbackGiven(100_000_000, 1, 1.0, "tutor"))
    writer.advance(1_050_000_000)  # less than flush_seconds after the open chunk began
    before = open_log(path).status()
    writer.advance(1_100_000_000)  # a full second of simulation with no event
    after = open_log(path).status()
    writer.close()
    assert (before.complete, before.count) == (False, 1)  # only the header chunk is on disk
    assert (after.complete, after.count) == (False, 2)
    assert "truncated after event 1 at t=0.100 s" in after.message


def test_writer_refuses_bad_events_and_leaves_the_log_readable(tmp_path: Path) -> None:
    path = tmp_path / "bad.mcap"
    header = sample_header()
    with LogWriter(path, header) as writer:
        writer.write(FeedbackGiven(2_000, 1, 1.0, "tutor"))
        with pytest.raises(LogError, match="earlier than the previous event"):
            writer.write(FeedbackGiven(1_000, 2, 1.0, "tutor"))
        with pytest.raises(LogError, match="one RunStarted header"):
            writer.write(header)
        with pytest.raises(LogError, match="non-finite"):
            writer.write(FeedbackGiven(3_000, 3, math.nan, "tutor"))
        with pytest.raises(LogError, match="t_ns must be a non-negative integer"):
            writer.write(FeedbackGiven(-5, 4, 1.0, "tutor"))
        assert writer.write(JointStates(4_000, {"RArmEly": 0.5})) == 2
    with pytest.raises(LogError, match="closed"):
        writer.write(FeedbackGiven(5_000, 5, 1.0, "tutor"))
    events, status = read_events(path)
    assert [e.KIND for e in events] == ["run_started", "feedback_given", "joint_states"]
    assert status.complete and status.ended is None and "no run_ended event" in status.message


def test_writer_rejects_bad_settings_without_leaving_a_file(tmp_path: Path) -> None:
    path = tmp_path / "none.mcap"
    with pytest.raises(LogError, match="flush_seconds"):
        LogWriter(path, sample_header(), flush_seconds=0)
    with pytest.raises(LogError, match="RunStarted"):
        LogWriter(path, RunEnded(0, "x"))  # type: ignore[arg-type]
    bad = sample_header()
    object.__setattr__(bad, "config", {"x": math.inf})
    with pytest.raises(LogError, match="non-finite"):
        LogWriter(path, bad)
    assert not path.exists()
