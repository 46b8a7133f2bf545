"""A foreign, corrupted or truncated side journal (issue 22 item 4): a journal counts only if it is
bound to its log and intact; otherwise ``mhbp log recover`` (and every reader) says in one line
that it was refused and uses the log's own chunks only. A cut journal (a writer killed while
syncing) keeps its whole records; a stale one (its chunk reached the log) adds nothing; one in the
earlier, unchecked format is refused.

The killed logs are the files a real writer leaves: it writes unbuffered, so a copy of its log and
journal taken between two events is what a SIGKILL at that instant leaves (the real kill is
``tests/recorders/test_log_crash.py``)."""

from __future__ import annotations

import re
import shutil
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from recorders.events import Event
from recorders.reader import open_log
from recorders.writer import LogWriter, journal_path
from tests.factories.samples import sample_header, sample_run
from tests.harness import run

CRASH = Path(__file__).resolve().parents[1] / "recorders" / "data" / "crash"


def run_events(run_id: str, seed: int, *, rng: int | None = None) -> list[Event]:
    """The header and events of a babbling-like run (``rng`` picks other events under the same header)."""
    return [sample_header(run_id=run_id, seed=seed), *sample_run(30.0, np.random.default_rng(seed if rng is None else rng))]


def killed(path: Path, events: list[Event], *, stop: int, chunk_size: int = 4096, journal_bytes: int = 300) -> Path:
    """The log and journal a writer of ``events`` (syncing after each) leaves when killed after the
    first event from ``stop`` on at which its journal, started again since, holds ``journal_bytes``
    or more (so the journal is about that size)."""
    live = path.with_name(f"live-{path.name}")
    writer = LogWriter(live, events[0], flush_seconds=1.0, chunk_size=chunk_size)
    size, restarted = 0, False
    for n, event in enumerate(events[1:], start=1):
        writer.write(event)
        writer.sync()
        size, before = journal_path(live).stat().st_size, size
        restarted |= n > stop and size < before
        if restarted and not path.exists() and size >= journal_bytes:
            shutil.copy(live, path)
            shutil.copy(journal_path(live), journal_path(path))
    assert path.exists(), "the journal never held enough: choose another stop"
    writer.close()
    live.unlink()
    return path


def chunks_only(log: Path) -> list[tuple]:
    """The raw events of ``log``'s own chunks (its journal set aside)."""
    journal = journal_path(log)
    aside = journal.with_name(journal.name + ".aside")
    journal.rename(aside)
    try:
        return list(open_log(log).raw())
    finally:
        aside.rename(journal)


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("journals")
    a = run_events("journal-a", 72)
    made = {
        "a": killed(d / "a.mcap", a, stop=150, journal_bytes=1000),
        "other-run": killed(d / "b.mcap", run_events("journal-b", 73), stop=150, journal_bytes=1000),
        "other-recording": killed(d / "a73.mcap", run_events("journal-a", 73), stop=150, journal_bytes=1000),
        "other-events": killed(d / "a74.mcap", run_events("journal-a", 72, rng=74), stop=150, journal_bytes=1000),
        "later": killed(d / "a-later.mcap", a, stop=260, journal_bytes=1000),
    }
    return made


def _beside(log: Path, journal_of: Path, tmp_path: Path, name: str = "log.mcap") -> Path:
    """A copy of ``log`` with the journal of ``journal_of`` beside it."""
    out = tmp_path / name
    shutil.copy(log, out)
    shutil.copy(journal_path(journal_of), journal_path(out))
    return out


def test_the_killed_log_reads_its_own_journal(logs: dict[str, Path]) -> None:
    """The baseline: a killed log with its own journal gets the synced events after its last chunk."""
    status = open_log(logs["a"]).status()
    own = chunks_only(logs["a"])
    assert not status.complete and status.count > len(own) + 3
    assert "more events from the journal a.mcap.journal" in status.message
    assert status.journal is not None and "events after the last whole chunk" in status.journal
    assert list(open_log(logs["a"]).raw())[: len(own)] == own


FOREIGN = {
    "other-run": ("a", "other-run", r"refused: it belongs to run 'journal-b', not to this log's run 'journal-a'"),
    "other-recording": ("a", "other-recording", r"refused: it was written for another log of run 'journal-a' \(its run header differs\)"),
    "other-events": ("a", "other-events", r"refused: (the log's bytes before byte \d+ are not the ones it was written after"
                                          r"|it continues the log after byte \d+, but the log's readable data ends)"),
    "lost-chunk": ("a", "later", r"refused: it continues the log after byte \d+, but the log's readable data ends at byte \d+"),
}


@pytest.mark.parametrize("case", sorted(FOREIGN))
def test_a_foreign_journal_is_refused_in_one_line_and_the_log_recovered_from_its_chunks(
        logs: dict[str, Path], tmp_path: Path, case: str) -> None:
    log_of, journal_of, reason = FOREIGN[case]
    log = _beside(logs[log_of], logs[journal_of], tmp_path)
    own = chunks_only(log)
    out = tmp_path / "recovered.mcap"
    result = run("log", "recover", log, out)
    assert result.code == 0, result.err
    refusals = [line for line in result.output.splitlines() if "refused" in line]
    assert len(refusals) == 1 and re.search(reason, refusals[0]), result.output
    assert "only the log's own chunks are read" in refusals[0]
    assert list(open_log(out).raw()) == own, "the recovered log holds the log's own chunks, nothing of the journal"
    assert open_log(out).header == open_log(log).header
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.mcap", "log.mcap.journal", "recovered.mcap"]
    info = run("log", "info", log)
    assert info.code == 0 and re.search(reason, info.out) and f"{len(own)} events kept" in info.out


def test_a_bit_flip_anywhere_in_the_journal_never_passes(tmp_path: Path) -> None:
    """Every byte of a journal flipped in turn ("sensor" becomes "censor"): the journal is refused,
    or (a length field made to run past the end) read as cut; never is an altered event read."""
    events = run_events("journal-flip", 5)
    log = killed(tmp_path / "flip.mcap", events, stop=30, journal_bytes=450)
    truth = list(open_log(log).raw())
    own = chunks_only(log)
    journal = journal_path(log).read_bytes()
    assert len(truth) >= len(own) + 2 and len(journal) > 400
    refused = 0
    for offset in range(len(journal)):
        flipped = bytearray(journal)
        flipped[offset] ^= 0x10
        journal_path(log).write_bytes(flipped)
        reader = open_log(log)
        kept = list(reader.raw())
        assert kept == truth[: len(kept)] and len(kept) >= len(own), offset
        note = reader.status().message  # one line, the journal's refusal in it
        assert "refused" in note or len(kept) < len(truth), (offset, "a flipped byte went unnoticed")
        refused += "refused" in note
    assert refused > len(journal) * 0.9


def test_a_flipped_letter_in_an_event_is_refused_and_recover_says_so(tmp_path: Path) -> None:
    events = run_events("journal-letter", 6)
    log = killed(tmp_path / "letter.mcap", events, stop=30, journal_bytes=450)
    own = chunks_only(log)
    journal = journal_path(log).read_bytes()
    at = journal.rindex(b'":"') + 3  # the first letter of the last string value in the journal
    journal_path(log).write_bytes(journal[:at] + bytes([journal[at] ^ 0x10]) + journal[at + 1 :])  # "sensor": "censor"
    status = open_log(log).status()
    assert re.search(r"journal letter.mcap.journal refused: record \d+ \(journal byte \d+\) has a bad CRC", status.message)
    assert list(open_log(log).raw()) == own
    out = tmp_path / "out.mcap"
    result = run("log", "recover", log, out)
    assert result.code == 0 and len([x for x in result.output.splitlines() if "refused" in x]) == 1, result.output
    assert list(open_log(out).raw()) == own


def test_a_truncated_journal_keeps_its_whole_records(tmp_path: Path) -> None:
    events = run_events("journal-cut", 7)
    log = killed(tmp_path / "cut.mcap", events, stop=30, journal_bytes=450)
    truth = list(open_log(log).raw())
    own = chunks_only(log)
    journal = journal_path(log).read_bytes()
    counts = []
    for size in range(len(journal) + 1):
        journal_path(log).write_bytes(journal[:size])
        reader = open_log(log)
        kept = list(reader.raw())
        assert kept == truth[: len(kept)] and "refused" not in reader.status().message, size
        counts.append(len(kept))
    assert counts[0] == len(own) and counts[-1] == len(truth)
    assert counts == sorted(counts) and counts[-2] < len(truth), "a cut loses the cut record only"
    assert len(set(counts)) == len(truth) - len(own) + 1, "each whole record adds its event"


def test_a_stale_journal_adds_nothing(tmp_path: Path) -> None:
    """Killed after a chunk reached the log but before the journal was emptied: the journal's
    events are all in that chunk, so none is read twice, and nothing is refused."""
    events = run_events("journal-stale", 8)
    live = tmp_path / "live.mcap"
    writer = LogWriter(live, events[0], flush_seconds=1.0, chunk_size=2048)
    before = tmp_path / "journal-before"
    for event in events[1:]:
        shutil.copy(journal_path(live), before)
        size = live.stat().st_size
        writer.write(event)
        writer.sync()
        if live.stat().st_size != size and before.stat().st_size > 0:  # this event closed a chunk
            break
    log = tmp_path / "stale.mcap"
    shutil.copy(live, log)
    shutil.copy(before, journal_path(log))
    writer.close()
    reader = open_log(log)
    assert list(reader.raw()) == chunks_only(log) and "journal" not in reader.status().message
    assert [i for i, *_ in reader.raw()] == list(range(reader.status().count))


def test_an_old_format_journal_is_refused_in_one_line(tmp_path: Path) -> None:
    """``killed.mcap.journal`` was written by the writer before this one (bare records, no binding,
    no checksums): it cannot be verified, so it is refused like a foreign one."""
    log = _beside(CRASH / "killed.mcap", CRASH / "killed.mcap", tmp_path, "killed.mcap")
    reason = "refused: it is in the earlier, unchecked journal format (no binding to its log, no checksums)"
    info = run("log", "info", log)
    assert info.code == 0 and reason in info.out and "199 events kept" in info.out, info.output
    out = tmp_path / "recovered.mcap"
    result = run("log", "recover", log, out)
    assert result.code == 0 and len([x for x in result.output.splitlines() if "refused" in x]) == 1, result.output
    assert open_log(out).status().count == 199 and open_log(out).status().complete


def test_a_journal_whose_head_checks_but_holds_another_header_hash_is_refused(logs: dict[str, Path], tmp_path: Path) -> None:
    """A head with a right CRC but a header hash that is not this log's (a crafted or mixed-up head),
    packed here from the format in ``recorders/_journal.py``: magic, u32 length, u64 chunk offset,
    u32 log CRC, u32 first event, 32-byte SHA-256, u32-prefixed run id, u32 CRC."""
    log = _beside(logs["a"], logs["a"], tmp_path)
    data = journal_path(log).read_bytes()
    assert data[:8] == b"\x89MHBPJ1\n"
    (length,) = struct.unpack_from("<I", data, 8)
    fields = bytearray(data[12 : 12 + length])
    fields[16:48] = bytes(32)  # the header hash
    start = data[:12] + bytes(fields)
    journal_path(log).write_bytes(start + struct.pack("<I", zlib.crc32(start)) + data[len(start) + 4 :])
    assert "refused: it was written for another log of run 'journal-a'" in open_log(log).status().message
    assert list(open_log(log).raw()) == chunks_only(log)
