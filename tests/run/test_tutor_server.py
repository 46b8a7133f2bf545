"""The tutor socket under a hostile local peer (real sockets on 127.0.0.1): a slow-loris peer and a
peer holding many connections do not block a reward, an oversized message is answered (not
reset), a retried reward is applied once, a flood of refused messages reaches the log as a few
aggregated events, and two recordings announce themselves in two files."""

from __future__ import annotations

import socket
import threading
from pathlib import Path

import pytest

from mhbp.errors import TutorError
from mhbp.run.tutor import MESSAGE_DEADLINE_S, TutorServer, send_reward
from mhbp.run.tutor_announce import find_announce
from mhbp.run.tutor_limits import BURST, MAX_LOGGED, RejectionGate
from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES, TutorRejected, TutorReward, build_message
from tests.harness import wait_until
from tests.factories.tutor_socket import exchange as _exchange


def _drain(server: TutorServer) -> list:
    items: list = []
    wait_until(lambda: items.extend(server.poll(0)) or any(isinstance(i, TutorReward) for i in items), "the reward queued")
    return items


def test_a_slow_loris_peer_does_not_block_a_reward(tmp_path: Path) -> None:
    announce = tmp_path / "t.json"
    with TutorServer("loris", announce=announce) as server:
        stop = threading.Event()

        def loris() -> None:  # one byte a second, never a newline: the old server waited 2 s per byte
            with socket.create_connection(("127.0.0.1", server.port)) as conn:
                while not stop.wait(1.0):
                    try:
                        conn.sendall(b"{")
                    except OSError:
                        return

        peer = threading.Thread(target=loris, daemon=True)
        peer.start()
        try:
            answer = send_reward(4.0, "through", announce=announce, timeout=MESSAGE_DEADLINE_S)
        finally:
            stop.set()
            peer.join(timeout=5)
        assert answer["ok"] and answer["queued"] == "reward"
        assert TutorReward(4.0, "through") in _drain(server)


def test_a_peer_holding_many_connections_does_not_block_a_reward(tmp_path: Path) -> None:
    announce = tmp_path / "t.json"
    with TutorServer("crowd", announce=announce) as server:
        held = [socket.create_connection(("127.0.0.1", server.port)) for _ in range(100)]
        try:
            answer = send_reward(2.0, announce=announce, timeout=MESSAGE_DEADLINE_S)
        finally:
            for conn in held:
                conn.close()
        assert answer["ok"]
        assert TutorReward(2.0, "") in _drain(server)


def test_a_held_connection_gets_an_answer_at_its_deadline(tmp_path: Path) -> None:
    with TutorServer("slow", announce=tmp_path / "t.json") as server:
        with socket.create_connection(("127.0.0.1", server.port), timeout=10) as conn:
            conn.sendall(b'{"token": ')  # and nothing more
            reply = conn.recv(1000)
    assert b"did not arrive whole within" in reply


@pytest.mark.parametrize("size", [MAX_MESSAGE_BYTES + 1, 10_000, 300_000])
def test_an_oversized_message_gets_an_answer_not_a_reset(tmp_path: Path, size: int) -> None:
    with TutorServer("big", announce=tmp_path / "t.json") as server:
        answer = _exchange(server.port, b"y" * size)  # ConnectionResetError here before
    assert answer == {"ok": False, "error": f"oversized message: more than {MAX_MESSAGE_BYTES} bytes"}


def test_a_retried_reward_with_the_same_id_is_applied_once(tmp_path: Path) -> None:
    with TutorServer("retry", announce=tmp_path / "t.json") as server:
        message = build_message(server.token, 10.0, "once", "a1b2c3")
        first, again = _exchange(server.port, message), _exchange(server.port, message)
        other = _exchange(server.port, build_message(server.token, 10.0, "once", "d4e5f6"))
        items = _drain(server)
        wait_until(lambda: items.extend(server.poll(0)) or len(items) >= 2, "both distinct rewards queued")
    assert first == {"ok": True, "queued": "reward"} and other == first
    assert again == {"ok": True, "queued": "reward", "duplicate": True}
    assert [i.message_id for i in items] == ["a1b2c3", "d4e5f6"]


def test_a_bad_message_id_is_refused(tmp_path: Path) -> None:
    with TutorServer("ids", announce=tmp_path / "t.json") as server:
        answer = _exchange(server.port, build_message(server.token, 1.0, "", "no spaces allowed"))
    assert answer["ok"] is False and "'id' must be" in answer["error"]


def test_a_flood_of_refused_messages_is_logged_as_a_burst_then_aggregated(tmp_path: Path) -> None:
    with TutorServer("flood", announce=tmp_path / "t.json") as server:
        for _ in range(300):
            assert _exchange(server.port, b"not json\n")["ok"] is False  # every message is answered
        items = server.poll(0)
    items += server.poll(0)  # the end of the run: what is still held
    assert all(isinstance(i, TutorRejected) for i in items)
    assert sum(i.count for i in items) == 300 == server.refused
    assert BURST <= len(items) <= BURST + 2, [i.count for i in items]
    assert items[-1].count > 1 and "not JSON" in items[-1].reason


def test_the_gate_logs_one_aggregate_a_second_and_stops_at_its_cap() -> None:
    now = [0.0]
    gate = RejectionGate(lambda: now[0], burst=2, cap=4)
    bad = TutorRejected("malformed message: not JSON", 9)
    logged = [gate.reject(bad) for _ in range(5)]
    assert logged[:2] == [bad, bad] and logged[2:] == [None, None, None]
    assert gate.take() is None  # no token yet: held
    now[0] = 1.0
    assert gate.take() == TutorRejected(bad.reason, 9, 3)
    for _ in range(10):
        assert gate.reject(bad) is None
    now[0] = 5.0
    last = gate.take()
    assert last is not None and last.count == 10 and last.reason.endswith("further refused messages of this run are not logged")
    now[0] = 9.0
    assert gate.reject(bad) is None and gate.take(final=True) is None  # capped: counted, not logged
    assert gate.refused == 16
    assert MAX_LOGGED >= BURST


def test_two_recordings_announce_in_two_files_and_the_client_asks_which(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    with TutorServer("run-one") as one, TutorServer("run-two") as two:
        assert one.announce != two.announce and one.announce.parent == two.announce.parent
        with pytest.raises(TutorError, match=r"2 recordings are listening for a tutor \(runs run-one, run-two\).*--run"):
            send_reward(1.0)
        assert send_reward(1.0, run="run-two")["run_id"] == "run-two"
        assert find_announce("run-one") == one.announce
        with pytest.raises(TutorError, match="no recording is listening for a tutor for run 'run-three'"):
            send_reward(1.0, run="run-three")
    with TutorServer("run-one"):
        assert send_reward(1.0)["run_id"] == "run-one"  # the only one: no --run needed
