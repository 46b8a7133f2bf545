"""The tutor message check and the local tutor server (real sockets on 127.0.0.1)."""

from __future__ import annotations

import json
import socket
import stat

import pytest

from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES, TutorRejected, TutorReward, build_message, parse_message
from mhbp.errors import TutorError
from mhbp.run.inputs import LogInputSource
from mhbp.run.tutor import TutorServer, send_reward
from mhbp.run.tutor_limits import BURST

TOKEN = "s3cret-token"


def _msg(**fields) -> bytes:
    return json.dumps({"token": TOKEN, "type": "reward", "value": 1, **fields}).encode()


def test_a_good_message_is_a_reward() -> None:
    assert parse_message(build_message(TOKEN, 10.0, "well done").rstrip(b"\n"), TOKEN) == TutorReward(10.0, "well done")
    assert parse_message(_msg(value=-2.5), TOKEN) == TutorReward(-2.5, "")


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"x" * (MAX_MESSAGE_BYTES + 1), "oversized"),
        (b"\xff\xfe", "not UTF-8"),
        (b"{not json", "not JSON"),
        (b"[1, 2]", "not a JSON object"),
        (json.dumps({"type": "reward", "value": 1}).encode(), "unauthenticated"),
        (json.dumps({"token": "guess-xyz", "type": "reward", "value": 1}).encode(), "unauthenticated"),
        (_msg(value=True), "'value' must be a number"),
        (_msg(value="10"), "'value' must be a number"),
        (_msg().replace(b'"value": 1', b'"value": NaN'), "finite"),
        (_msg(value=1e9), "finite"),
        (_msg(type="exec"), "'type' must be"),
        (_msg(note="x" * 201), "'note'"),
        (_msg(note="line\nbreak"), "'note'"),
        (_msg(extra=1), "unknown field"),
        (b"[" * 100_000, "oversized"),
        (b"[" * 4000, "nested too deeply"),
        (_msg().replace(b'"value": 1', b'"value": 1' + b"0" * 400), "finite"),
        (_msg().replace(b'"value": 1', b'"value": 1e999'), "finite"),
    ],
)
def test_bad_messages_are_rejected_with_a_reason(data: bytes, reason: str) -> None:
    result = parse_message(data, TOKEN)
    assert isinstance(result, TutorRejected)
    assert reason in result.reason
    assert result.size == len(data)
    assert TOKEN not in result.reason and "guess-xyz" not in result.reason


def test_server_accepts_rewards_and_rejects_bad_input(tmp_path) -> None:
    announce = tmp_path / "tutor" / "current.json"
    with TutorServer("run-x", announce=announce) as server:
        info = json.loads(announce.read_text())
        assert info["host"] == "127.0.0.1" and info["port"] == server.port and info["run_id"] == "run-x"
        assert stat.S_IMODE(announce.stat().st_mode) == 0o600
        assert stat.S_IMODE(announce.parent.stat().st_mode) == 0o700
        answer = send_reward(10.0, "good", announce=announce)
        assert answer["ok"] and answer["run_id"] == "run-x"
        with socket.create_connection(("127.0.0.1", server.port)) as conn:
            conn.sendall(json.dumps({"token": "guess", "type": "reward", "value": 5}).encode() + b"\n")
            assert b"unauthenticated" in conn.recv(1000)
        with socket.create_connection(("127.0.0.1", server.port)) as conn:
            conn.sendall(b"y" * 10_000)
            assert b"oversized" in conn.recv(1000)
        items = server.poll(0)  # the server queues a message before it answers, and every answer is in
        assert len(items) == 3, items
        assert items[0] == TutorReward(10.0, "good")
        assert [type(i) for i in items[1:]] == [TutorRejected, TutorRejected]
    assert not announce.exists(), "the announce file goes away with the server"


def test_client_errors_are_clear(tmp_path) -> None:
    with pytest.raises(TutorError, match="no recording is listening"):
        send_reward(1.0, announce=tmp_path / "none.json")
    stale = tmp_path / "stale.json"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    stale.write_text(json.dumps({"port": port, "token": "t", "run_id": "gone"}))
    with pytest.raises(TutorError, match="does not answer"):
        send_reward(1.0, announce=stale, timeout=1.0)


def test_log_input_source_replays_by_time() -> None:
    source = LogInputSource([(5, TutorReward(1.0)), (5, TutorRejected("bad", 3)), (9, TutorReward(2.0))])
    assert source.poll(4) == []
    assert source.poll(5) == [TutorReward(1.0), TutorRejected("bad", 3)]
    assert source.poll(100) == [TutorReward(2.0)]
    assert source.poll(200) == []


def test_server_survives_random_bytes_and_still_serves(tmp_path) -> None:
    import numpy as np

    rng = np.random.default_rng(0)
    announce = tmp_path / "t" / "current.json"
    pieces = [b'{"token":', b'"value":', b"1" * 500, b"[", b"]", b"{", b"}", b"\xff", b"NaN", b'"', b"\\u0000", b"\n"]
    with TutorServer("fuzz", announce=announce) as server:
        blobs = []
        for i in range(40):
            if i % 2:
                blob = bytes(rng.integers(0, 256, size=int(rng.integers(1, 300)), dtype=np.uint8))
            else:
                blob = b"".join(pieces[int(k)] for k in rng.integers(0, len(pieces), size=int(rng.integers(1, 30))))
            blobs.append(blob)
            with socket.create_connection(("127.0.0.1", server.port)) as conn:
                conn.sendall(blob)
                conn.shutdown(socket.SHUT_WR)
                conn.recv(1000)
        assert send_reward(3.0, announce=announce)["ok"]
        items = server.poll(0)  # each message was checked before its answer came back
    items += server.poll(0)  # after the end: what the rejection gate still held
    rejected = [i for i in items if isinstance(i, TutorRejected)]
    assert sum(i.count for i in rejected) == len(blobs) == server.refused, "every refused message counted, none lost"
    assert len(rejected) <= BURST + 1, "a flood is logged as a burst and then aggregated"
    assert [i for i in items if isinstance(i, TutorReward)] == [TutorReward(3.0, "")]
