"""The writer's bytes (issue 20 item 3): it packs its chunks itself, and the bytes stay those of the
writer before it, which called the ``mcap`` package's ``Writer``.

* every shipped log, written again from its own events with its own settings, is the same bytes;
* so are the two crash-style fixtures in ``data/crash/``, made by the writer before this one (lead
  at 39023f6, ``mcap.writer.Writer`` inside): ``killed.mcap`` is the file it left when it was killed
  after event 215 with 4 KiB chunks (the chunks hold events 0–198; ``killed.mcap.journal`` beside it is
  its journal, in the earlier format), ``recovered.mcap`` is ``mhbp log recover`` of the two
  (no ``run_ended``, the recovery note, 13 chunks);
* any log is what ``mcap.writer.Writer`` makes of the same calls, over many chunk sizes, including
  the ones where registering a kind closes a chunk; the plain ``mcap`` reader reads it, CRCs checked.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, Writer

from mhbp.paths import LOGS_DIR
from recorders.events import Event, RunEnded, encode
from recorders.reader import open_log
from recorders.writer import LogWriter
from tests.factories.samples import one_of_each, sample_header, sample_run

SHIPPED = sorted(LOGS_DIR.glob("*.mcap"))
CRASH = Path(__file__).parent / "data" / "crash"
CHUNK_SIZE = 1024 * 1024
"""The writer's default chunk size."""


def _settings(reader) -> dict:  # noqa: ANN001 - a LogReader
    values = reader.metadata["mhbp.writer"]
    return {"flush_seconds": int(values["flush_ns"]) / 1e9, "chunk_size": int(values["chunk_size"])}


def rewrite(source: Path, out: Path) -> Path:
    """``source``'s events written again by the writer, with its settings and its extra metadata."""
    reader = open_log(source)
    events = list(reader.events())
    extra = {k: v for k, v in reader.metadata.items() if k not in ("mhbp.run_header", "mhbp.writer")}
    ended = events[-1] if isinstance(events[-1], RunEnded) else None
    with LogWriter(out, events[0], metadata=extra, **_settings(reader)) as writer:
        for event in events[1 : len(events) - (ended is not None)]:
            writer.write(event)
        writer.close(ended)
    return out


@pytest.mark.parametrize("log", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_shipped_log_written_again_from_its_events_is_the_same_bytes(log: Path, tmp_path: Path) -> None:
    assert rewrite(log, tmp_path / log.name).read_bytes() == log.read_bytes()


def test_a_recovered_log_written_again_from_its_events_is_the_same_bytes(tmp_path: Path) -> None:
    source = CRASH / "recovered.mcap"
    status = open_log(source).status()
    assert status.complete and status.ended is None and len(open_log(source)._layout.chunks) == 13
    assert rewrite(source, tmp_path / "recovered.mcap").read_bytes() == source.read_bytes()


def test_a_killed_writer_leaves_the_bytes_the_writer_before_left(tmp_path: Path) -> None:
    source = CRASH / "killed.mcap"
    reader = open_log(source)  # its old-format journal is refused: the events of its chunks
    events = list(reader.events())
    assert len(events) == 199 and not reader.status().complete
    out = tmp_path / "killed.mcap"
    writer = LogWriter(out, events[0], **_settings(reader))
    for event in events[1:]:
        writer.write(event)
    assert out.read_bytes() == source.read_bytes()  # on disk now, the writer still open: what a kill leaves
    writer.abandon()


def with_mcap(path: Path, events: list[Event], ours: Path, *, chunk_size: int) -> bytes:
    """The same log through ``mcap.writer.Writer``, with the calls the writer before this one made
    (the header's and the metadata's, schemas' and channels' values are read from ``ours``: what is
    compared is how the records are laid out, chunked, indexed and checksummed)."""
    with ours.open("rb") as f:
        reader = make_reader(f)
        head = reader.get_header()
        metadata = [(m.name, m.metadata) for m in reader.iter_metadata()]
        summary = reader.get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    with path.open("wb") as f:
        writer = Writer(f, chunk_size=chunk_size, compression=CompressionType.ZSTD, enable_data_crcs=True)
        writer.start(profile=head.profile, library=head.library)
        for name, values in metadata:
            writer.add_metadata(name, values)
        registered: dict[str, int] = {}
        for index, event in enumerate(events):
            topic = type(event).TOPIC
            if topic not in registered:
                channel = channels[topic]
                schema = summary.schemas[channel.schema_id]
                schema_id = writer.register_schema(schema.name, schema.encoding, schema.data)
                registered[topic] = writer.register_channel(topic, channel.message_encoding, schema_id, channel.metadata)
            writer.add_message(registered[topic], log_time=event.t_ns, data=encode(event),
                               publish_time=event.t_ns, sequence=index)
            if index == 0:
                writer.flush()  # the header is on disk at once
        writer.finish()
    return path.read_bytes()


def _chunk_ends(path: Path) -> list[type]:
    """The type of the last record of each chunk."""
    with path.open("rb") as f:
        chunks = [r for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
    return [type(breakup_chunk(chunk, validate_crc=True)[-1]) for chunk in chunks]


def test_every_log_is_what_mcap_s_writer_makes_of_the_same_calls(tmp_path: Path) -> None:
    header = sample_header(seed=9)
    body = [*sample_run(3.0, np.random.default_rng(9)), *one_of_each(4_000_000_000)]  # rare kinds come late
    events = [header, *body]
    registration_closed_a_chunk = False
    for chunk_size in [*range(1024, 1700, 7), 4096, 65_536, CHUNK_SIZE]:
        ours, theirs = tmp_path / f"ours-{chunk_size}.mcap", tmp_path / f"theirs-{chunk_size}.mcap"
        with LogWriter(ours, header, flush_seconds=0.5, chunk_size=chunk_size) as writer:
            for n, event in enumerate(body[:-1]):
                writer.write(event)
                if n % 5 == 0:
                    writer.sync()  # byte-neutral
            writer.close(body[-1])
        assert ours.read_bytes() == with_mcap(theirs, events, ours, chunk_size=chunk_size), chunk_size
        registration_closed_a_chunk |= any(kind in (Schema, Channel) for kind in _chunk_ends(ours))
    assert registration_closed_a_chunk, "no chunk size made a registration close a chunk: the sweep misses that path"


def test_the_plain_mcap_readers_read_a_many_chunk_log(tmp_path: Path) -> None:
    header = sample_header(seed=3)
    body = [*sample_run(20.0, np.random.default_rng(3)), *one_of_each(21_000_000_000)]
    path = tmp_path / "many.mcap"
    with LogWriter(path, header, chunk_size=2048) as writer:
        for event in body[:-1]:
            writer.write(event)
        writer.close(body[-1])
    assert len(open_log(path)._layout.chunks) > 10
    with path.open("rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)  # every chunk's CRC, the summary's
    assert sum(type(r).__name__ == "Message" for r in records) == len(body) + 1
    assert type(records[-1]).__name__ == "Footer"
    with path.open("rb") as f:
        reader = make_reader(f, validate_crcs=True)
        summary = reader.get_summary()
        messages = [m for _, _, m in reader.iter_messages(log_time_order=False)]
    assert [m.sequence for m in messages] == list(range(len(body) + 1))
    assert [m.data for m in messages] == [encode(e) for e in [header, *body]]
    assert summary.statistics.message_count == len(body) + 1
    assert sum(summary.statistics.channel_message_counts.values()) == len(body) + 1
