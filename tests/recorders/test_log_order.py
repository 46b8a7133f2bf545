"""Logs whose events are numbered twice, out of order or carry a second header: every command
(``log info``, ``log cat``, ``project``, ``log recover``) refuses them alike, and the message does not
send the user to a ``log recover`` that cannot help."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from mcap.writer import CompressionType, Writer
from typer.testing import CliRunner

from mhbp.cli.app import app
from recorders.events import encode
from tests.factories.samples import sample_header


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
    runner = CliRunner()
    for args in (["log", "info", str(log)], ["log", "cat", str(log)],
                 ["log", "recover", str(log), str(tmp_path / "fixed.mcap")],
                 ["project", str(log), "--no-neo4j", "--tables", str(tmp_path / "tables"), "--no-progress"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        lines = [line for line in result.output.splitlines() if line.startswith("error:")]
        assert len(lines) == 1 and what in lines[0], (args, result.output)
        assert "cannot repair" in lines[0] and "keeps the chunks before the damage" not in lines[0], (args, lines)
    assert not (tmp_path / "fixed.mcap").exists()
    assert not list(tmp_path.glob("tables/**/*.parquet"))
