"""Crafted logs (issue 16 item 6): values no mHBP writer produces are refused at decode, the same
way in every command — one line naming the event, a non-zero exit, nothing stored, no Parquet.

Each log is a real mHBP log whose one crafted event carries hand-written JSON bytes (swapped in by
the ``mcap`` package's own writer: mHBP's writer never writes such bytes)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from mhbp.errors import LogCorruptError, LogVersionError
from projections.graph import GraphProjector
from recorders.events import PerceptionRecorded, decode, encode
from recorders.writer import LogWriter
from tests.factories.samples import sample_header, sample_run
from tests.harness import invoke


BASE = b'{"action_id":null,"perception_id":%s,"name":%s,"source":"motor","t_ns":%d,"v":1,"value":%s}'
CASES = {
    "deep": (b"7", b"[" * 100_000 + b"]" * 100_000, b"0.5", "nested deeper than 16"),
    "digits": (b"9" * 100_000, b'"RArmEly"', b"0.5", "integer literal of 100000 digits"),
    "huge-id": (str(10**30).encode(), b'"RArmEly"', b"0.5", "outside the 64-bit range"),
    "int64+1": (str(2**63).encode(), b'"RArmEly"', b"0.5", "outside the 64-bit range"),
    "long-name": (b"7", b'"' + b"x" * 10_000_000 + b'"', b"0.5", "a string of 10000000 characters"),
    "infinity": (b"7", b'"RArmEly"', b"Infinity", "non-finite number Infinity"),
    "nan": (b"7", b'"RArmEly"', b"NaN", "non-finite number NaN"),
    "overflow": (b"7", b'"RArmEly"', b"1e999", "non-finite number inf"),
}


def crafted_log(path: Path, run_id: str, case: str) -> tuple[Path, int]:
    """A small real log whose event at the returned index carries the crafted payload of ``case``.

    The log is written by the real writer, then copied record by record by the ``mcap`` package's
    own ``Writer`` (as a tool outside mHBP would) with that one message's bytes swapped."""
    pid, name, value, _ = CASES[case]
    events = list(sample_run(3.0, np.random.default_rng(4)))
    at = len(events) // 2
    marker = PerceptionRecorded(t_ns=events[at - 1].t_ns, perception_id=10**6, name="crafted", value=0.0)
    header = dataclasses.replace(sample_header(seed=4), run_id=run_id)
    real = path.with_name(f"{path.stem}.real.mcap")
    with LogWriter(real, header) as writer:
        for event in events[:at]:
            writer.write(event)
        index = writer.write(marker)
        for event in events[at:]:
            writer.write(event)
    raw = BASE % (pid, name, marker.t_ns, value)
    with real.open("rb") as source, path.open("wb") as out:
        reader = make_reader(source)
        copy = Writer(out, compression=CompressionType.ZSTD, enable_data_crcs=True)
        head = reader.get_header()
        copy.start(profile=head.profile, library=head.library)
        for record in reader.iter_metadata():
            copy.add_metadata(record.name, record.metadata)
        schemas: dict[int, int] = {}
        channels: dict[int, int] = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.id not in channels:
                if schema.id not in schemas:
                    schemas[schema.id] = copy.register_schema(schema.name, schema.encoding, schema.data)
                channels[channel.id] = copy.register_channel(channel.topic, channel.message_encoding,
                                                             schemas[schema.id], channel.metadata)
            copy.add_message(channels[channel.id], log_time=message.log_time, publish_time=message.publish_time,
                             sequence=message.sequence, data=raw if message.sequence == index else message.data)
        copy.finish()
    real.unlink()
    return path, index


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_command_refuses_a_crafted_event_with_one_line(case, tmp_path, run_id, cleanup, neo4j_driver,
                                                              neo4j_settings) -> None:
    cleanup.append(run_id)
    log, index = crafted_log(tmp_path / f"{case}.mcap", run_id, case)
    expected = CASES[case][3]
    tables = tmp_path / "tables"
    for args in (["log", "cat", str(log)], ["log", "info", str(log)],
                 ["project", str(log), "--no-progress", "--tables", str(tables)]):
        result = invoke(*args)
        assert result.code != 0, (args, result.output)
        assert result.exception is None, (args, repr(result.exception))
        errors = [line for line in result.output.splitlines() if line.startswith("error:")]
        assert len(errors) == 1, (args, result.output[-2000:])
        assert f"event {index}" in errors[0] and expected in errors[0], (args, errors[0][:500])
        assert len(errors[0]) < 600, (args, "the error line quotes the crafted value")
    assert GraphProjector(neo4j_driver, neo4j_settings.database).position(run_id) is None  # nothing stored
    assert not tables.exists() or not any(tables.rglob("*.parquet"))  # no partial Parquet


def test_the_bounds_are_the_same_on_both_sides() -> None:
    """What the writer refuses to encode, the reader refuses to decode (and the edges pass)."""
    ok = PerceptionRecorded(t_ns=1, perception_id=2**63 - 1, name="n" * 4096, value=1e308)
    assert decode(ok.KIND, encode(ok)) == ok
    for bad in (PerceptionRecorded(t_ns=1, perception_id=2**63, name="n", value=0.0),
                PerceptionRecorded(t_ns=1, perception_id=1, name="n" * 4097, value=0.0),
                PerceptionRecorded(t_ns=1, perception_id=1, name="n", value=float("nan"))):
        with pytest.raises(LogVersionError):
            encode(bad)
    with pytest.raises(LogCorruptError, match="outside the 64-bit range"):
        decode(ok.KIND, encode(ok).replace(b'"perception_id":9223372036854775807', b'"perception_id":-9223372036854775809'))
    reader_error = None
    try:
        decode(ok.KIND, b'{"t_ns":1,"v":1,"perception_id":1,"name":"n","value":' + b"[" * 20 + b"]" * 20 + b"}")
    except LogCorruptError as exc:
        reader_error = exc.message
    assert reader_error is not None and "nested deeper than 16" in reader_error
