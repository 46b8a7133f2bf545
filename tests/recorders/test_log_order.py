"""Logs whose events are numbered twice, out of order or carry a second header: every command
(``log info``, ``log cat``, ``project``, ``log recover``) refuses them alike, and the message does not
send the user to a ``log recover`` that cannot help."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from mcap.writer import CompressionType, Writer
from recorders.events import encode
from tests.factories.samples import sample_header
from tests.harness import invoke


def _foreign_log(path: Path, rows: list[tuple[str, str, dict]], sequences: list[int]) -> Path:
    """A log written with the plain mcap package: ``(kind, topic, payload)`` rows with the given sequence numbers."""
    buffer = io.BytesIO()
    writer = Writer(buffer, compression=CompressionType.ZSTD)
    writer.start(profile="mhbp", library="someone-else/0")
    channels: dict[str, int] = {}
    for (kind, topic, payload), sequence in zip(rows, sequences, strict=True):
        if kind not in channels:
            schema = writer.register_schema(kind, "jsonschema", b"{}")
            channels[kind] = writer.register_channel(topic, "json", schema, {"kind": kind})
        writer.add_message(channels[kind], log_time=payload["t_ns"], data=json.dumps(payload).encode(),
                           publish_time=payload["t_ns"], sequence=sequence)
    writer.finish()
    path.write_bytes(buffer.getvalue())
    return path


_HEADER = ("run_started", "/mhbp/run", json.loads(encode(sample_header())))
_END = ("run_ended", "/mhbp/end", {"v": 1, "t_ns": 5, "reason": "completed"})

CASES = {
    "duplicate sequence": ([_HEADER, _END], [0, 0], "carries sequence number 0"),
    "skipped sequence": ([_HEADER, _END], [0, 2], "carries sequence number 2"),
    "two headers": ([_HEADER, _HEADER, _END], [0, 1, 2], "only event 0 is the run header"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_command_refuses_it_and_none_advises_recover(tmp_path: Path, case: str) -> None:
    rows, sequences, what = CASES[case]
    log = _foreign_log(tmp_path / "odd.mcap", rows, sequences)
    for args in (["log", "info", log], ["log", "cat", log], ["log", "recover", log, tmp_path / "fixed.mcap"],
                 ["project", log, "--no-neo4j", "--tables", tmp_path / "tables", "--no-progress"]):
        result = invoke(*args)
        assert result.code == 2, (args, result.output)
        line = result.one_error_line()
        assert what in line and "cannot repair" in line and "keeps the chunks before the damage" not in line, (args, line)
    assert not (tmp_path / "fixed.mcap").exists()
    assert not list(tmp_path.glob("tables/**/*.parquet"))
