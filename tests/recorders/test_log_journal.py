"""The journal: ``LogWriter.sync`` makes events durable without closing a chunk or changing the log's bytes."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from recorders.reader import open_log, read_events
from recorders.recovery import recover
from recorders.writer import LogWriter, journal_path
from tests.factories.samples import sample_header, sample_run


def _write(path: Path, events: list, *, sync_every: int | None, stop_at: int | None = None,
           copy_to: Path | None = None) -> LogWriter:
    writer = LogWriter(path, sample_header(seed=5), flush_seconds=1.0)
    for n, event in enumerate(events):
        writer.write(event)
        if sync_every and n % sync_every == 0:
            writer.sync()
        if stop_at is not None and n == stop_at:
            assert copy_to is not None  # "kill": copy the files as they are on disk now
            shutil.copy(path, copy_to)
            shutil.copy(journal_path(path), journal_path(copy_to))
    return writer


def test_sync_does_not_change_the_bytes_of_the_log(tmp_path: Path) -> None:
    events = list(sample_run(6.0, np.random.default_rng(5)))
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    _write(a, events, sync_every=None).close()
    _write(b, events, sync_every=3).close()
    assert a.read_bytes() == b.read_bytes()
    assert not journal_path(b).exists()  # a finished log leaves no journal behind


def test_a_killed_writer_keeps_every_synced_event_through_its_journal(tmp_path: Path) -> None:
    events = list(sample_run(6.0, np.random.default_rng(5)))
    live = tmp_path / "live.mcap"
    killed = tmp_path / "killed.mcap"
    stop = len(events) // 2
    writer = _write(live, events, sync_every=1, stop_at=stop, copy_to=killed)
    writer.close()
    reader = open_log(killed)
    assert not reader.status().complete
    assert "from the journal" in reader.status().message
    kept = list(reader.events())
    assert kept[1:] == events[: stop + 1]  # everything synced, nothing more
    assert reader.status().count == stop + 2
    out = tmp_path / "recovered.mcap"
    recover(killed, out)
    recovered, status = read_events(out)
    assert status.complete and recovered[1:] == events[: stop + 1]


def test_durable_counts_only_what_reached_the_os(tmp_path: Path) -> None:
    events = list(sample_run(3.0, np.random.default_rng(5)))
    writer = LogWriter(tmp_path / "d.mcap", sample_header(seed=5), flush_seconds=1.0)
    assert writer.durable == 1  # the header is flushed at once
    writer.write(events[0])
    assert writer.durable == 1 and writer.count == 2
    writer.sync()
    assert writer.durable == 2
    writer.close()
    assert writer.durable == writer.count


def test_a_journal_cut_inside_a_record_keeps_the_whole_records_before_it(tmp_path: Path) -> None:
    events = list(sample_run(6.0, np.random.default_rng(5)))
    live, killed = tmp_path / "live.mcap", tmp_path / "killed.mcap"
    stop = len(events) // 2
    _write(live, events, sync_every=1, stop_at=stop, copy_to=killed).close()
    whole = list(open_log(killed).events())
    journal = journal_path(killed)
    journal.write_bytes(journal.read_bytes()[:-3])
    cut = list(open_log(killed).events())
    assert cut == whole[:-1]
