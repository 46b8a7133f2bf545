"""Event versions in logs (older upcast, newer and unknown refused) and the byte-relevant package versions."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from mcap.writer import CompressionType, Writer

from mhbp.errors import LogVersionError
from tests.factories.samples import sample_header
from recorders.events import JointStates, encode
from recorders.reader import read_events
from recorders.versions import current_versions, version_mismatches


def _foreign_log(path: Path, messages: list[tuple[str, str, dict]]) -> None:
    """A log written with the plain mcap package: our header, then ``(kind, topic, payload)`` messages."""
    buffer = io.BytesIO()
    writer = Writer(buffer, compression=CompressionType.ZSTD)
    writer.start(profile="mhbp", library="someone-else/0")
    header = sample_header()
    channels: dict[str, int] = {}
    rows = [("run_started", "/mhbp/run", json.loads(encode(header))), *messages]
    for index, (kind, topic, payload) in enumerate(rows):
        if kind not in channels:
            schema = writer.register_schema(kind, "jsonschema", b"{}")
            channels[kind] = writer.register_channel(topic, "json", schema, {"kind": kind})
        data = json.dumps(payload).encode()
        writer.add_message(channels[kind], log_time=payload["t_ns"], data=data, publish_time=payload["t_ns"],
                           sequence=index)
    writer.finish()
    path.write_bytes(buffer.getvalue())


def test_an_older_joint_states_payload_is_upcast(tmp_path: Path) -> None:
    path = tmp_path / "v1.mcap"
    v1 = {"v": 1, "t_ns": 5, "positions": {"RArmEly": 0.25}}
    v2 = {"v": 2, "t_ns": 6, "positions": {"RArmEly": 0.5}, "velocities": {"RArmEly": -1.0}}
    _foreign_log(path, [("joint_states", "/mhbp/joints", v1), ("joint_states", "/mhbp/joints", v2)])
    events, status = read_events(path)
    assert status.complete and status.count == 3
    assert events[1] == JointStates(5, {"RArmEly": 0.25}, {})
    assert events[2] == JointStates(6, {"RArmEly": 0.5}, {"RArmEly": -1.0})
    assert JointStates.VERSION == 2  # re-encoding writes the current version
    assert json.loads(encode(events[1]))["v"] == 2


def test_a_newer_version_is_refused_with_the_place(tmp_path: Path) -> None:
    path = tmp_path / "v99.mcap"
    _foreign_log(path, [("joint_states", "/mhbp/joints", {"v": 99, "t_ns": 5, "positions": {}})])
    with pytest.raises(LogVersionError, match=r"event 1: joint_states event has schema version 99, newer") as info:
        read_events(path)
    assert "upgrade mhbp" in str(info.value) and "byte" in str(info.value)


def test_an_unknown_kind_is_refused_with_a_suggestion(tmp_path: Path) -> None:
    path = tmp_path / "kind.mcap"
    _foreign_log(path, [("joint_state", "/mhbp/joint", {"v": 1, "t_ns": 5, "positions": {}})])
    with pytest.raises(LogVersionError, match=r"unknown event kind 'joint_state' \(did you mean 'joint_states'\?\)"):
        read_events(path)


def test_current_versions_name_everything_that_changes_bytes() -> None:
    versions = current_versions()
    assert set(versions) == {"python", "mhbp", "mujoco", "mcap", "zstandard", "numpy", "msgspec", "libzstd"}
    assert versions["mcap"] == "1.6.0" and versions["zstandard"] == "0.25.0"  # the pins in constraints.txt
    assert list(versions) == sorted(versions)
    assert version_mismatches(versions) == []


def test_version_mismatches_are_one_readable_line_each() -> None:
    recorded = dict(current_versions())
    recorded["mujoco"] = "3.0.0"
    del recorded["numpy"]
    recorded["pandas"] = "2.0"
    lines = version_mismatches(recorded)
    assert len(lines) == 3
    assert f"mujoco: the log was recorded with 3.0.0, this environment has {current_versions()['mujoco']}" in lines
    assert any(line.startswith("numpy: the log was recorded with not recorded") for line in lines)
    assert "pandas: the log was recorded with 2.0, this environment has not known here" in lines


def test_an_older_input_rejected_payload_is_upcast_with_count_one(tmp_path: Path) -> None:
    from recorders.events import InputRejected

    path = tmp_path / "rejected-v1.mcap"
    v1 = {"v": 1, "t_ns": 5, "reason": "malformed message: not JSON", "size": 9}
    v2 = {"v": 2, "t_ns": 6, "reason": "malformed message: not JSON", "size": 9, "count": 40}
    _foreign_log(path, [("input_rejected", "/mhbp/input", v1), ("input_rejected", "/mhbp/input", v2)])
    events, status = read_events(path)
    assert status.complete and events[1:] == [InputRejected(5, v1["reason"], 9, 1), InputRejected(6, v2["reason"], 9, 40)]
    assert json.loads(encode(events[1])) == {**v1, "v": 2, "count": 1}
