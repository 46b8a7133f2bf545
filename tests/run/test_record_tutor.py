"""A human tutor over the socket during a real recording: rewards land in the log, bad input is rejected."""

from __future__ import annotations

import json
import socket

from mhbp.run.record import record, resolve_config
from mhbp.run.inputs import LogInputSource, inputs_from_log
from mhbp.run.tutor import send_reward
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, InputRejected, RunEnded
from recorders.reader import read_events
from tests.factories.tutor_socket import exchange as _send_raw


def test_tutor_reward_and_rejection_land_in_the_log(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=8, tutor="human")
    announce = tmp_path / "tutor" / "current.json"
    out = tmp_path / "tutored.mcap"
    done: dict[str, int] = {}

    def on_step(stats) -> None:
        if stats.sim_ns >= 2 * 10**9 and "reward" not in done:
            done["reward"] = stats.sim_ns
            send_reward(7.0, "arm up, well done", announce=announce)
        if stats.sim_ns >= 4 * 10**9 and "bad" not in done:
            done["bad"] = stats.sim_ns
            port = json.loads(announce.read_text())["port"]
            with socket.create_connection(("127.0.0.1", port)) as conn:
                conn.sendall(b'{"token": "not-the-token", "type": "reward", "value": 1000}\n')
                conn.recv(200)
            with socket.create_connection(("127.0.0.1", port)) as conn:
                conn.sendall(b"__import__('os').system('true')\n")
                conn.recv(200)

    result = record(config, 1, out=out, driver=neo4j_driver, database=neo4j_settings.database,
                    on_step=on_step, tutor_announce=announce, run_id=run_id)
    try:
        assert result.completed
        events, status = read_events(out)
        assert status.complete and isinstance(events[-1], RunEnded) and events[-1].reason == "completed"
        rewards = [e for e in events if isinstance(e, FeedbackGiven)]
        assert [(r.value, r.source, r.note) for r in rewards] == [(7.0, "tutor", "arm up, well done")]
        assert rewards[0].t_ns >= done["reward"], "applied at a later deterministic point, at simulation time"
        rejected = [e for e in events if isinstance(e, InputRejected)]
        assert [r.reason.split(":")[0] for r in rejected] == ["unauthenticated message", "malformed message"]
        assert all(r.t_ns >= done["bad"] for r in rejected)
        assert not announce.exists()
        assert result.stats.rejected_inputs == 2
        # the tutor input is in the log, so re-applying it from there gives the same bytes
        again = tmp_path / "again.mcap"
        record(config, 1, out=again, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id,
               inputs=LogInputSource(inputs_from_log(events)))
        assert again.read_bytes() == out.read_bytes()
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)


class _LateInput:
    """An input source whose only message arrives while the run is closing (as with a reward
    acknowledged just before Ctrl-C): ``close()`` is when the last message lands."""

    def __init__(self) -> None:
        self.closed = False
        self._delivered = False

    def close(self) -> None:
        self.closed = True

    def poll(self, now_ns: int):
        from mhbp.run.tutor import TutorReward

        if self.closed and not self._delivered:
            self._delivered = True
            return [TutorReward(3.0, "last words")]
        return []


def test_a_message_queued_at_the_end_of_the_run_is_logged(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=3, tutor="human")
    out = tmp_path / "late.mcap"
    source = _LateInput()
    result = record(config, 2, out=out, driver=neo4j_driver, database=neo4j_settings.database,
                    run_id=run_id, inputs=source)
    try:
        events, status = read_events(out)
        assert status.complete and source.closed
        rewards = [e for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
        assert [(r.value, r.note) for r in rewards] == [(3.0, "last words")]
        assert isinstance(events[-1], RunEnded) and rewards[0].t_ns == events[-1].t_ns
        # and re-applied from the log, the run has the same bytes
        again = tmp_path / "late-again.mcap"
        record(config, 2, out=again, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id,
               inputs=LogInputSource(inputs_from_log(events)))
        assert again.read_bytes() == out.read_bytes()
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)


def test_a_retried_reward_is_logged_once_and_a_flood_as_a_few_counted_events(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    from mhbp.run.tutor_limits import BURST
    from mhbp.run.tutor_protocol import build_message

    config = resolve_config("baseline", sim_seconds=6, tutor="human")
    announce = tmp_path / "tutor" / "run.json"
    out = tmp_path / "tutored.mcap"
    answers: list[dict] = []

    def on_step(stats) -> None:
        if stats.sim_ns >= 2 * 10**9 and not answers:
            info = json.loads(announce.read_text())
            message = build_message(info["token"], 5.0, "once", "retry-1")
            answers.append(_send_raw(info["port"], message))
            answers.append(_send_raw(info["port"], message))  # the client's retry: same id
            for _ in range(200):  # a local peer floods the socket with garbage
                answers.append(_send_raw(info["port"], b"garbage\n"))

    result = record(config, 1, out=out, driver=neo4j_driver, database=neo4j_settings.database,
                    on_step=on_step, tutor_announce=announce, run_id=run_id)
    try:
        events, status = read_events(out)
        assert status.complete and result.completed
        assert answers[1].get("duplicate") is True and all(not a["ok"] for a in answers[2:])
        rewards = [(e.value, e.note) for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
        assert rewards == [(5.0, "once")], "the retry applied nothing"
        rejected = [e for e in events if isinstance(e, InputRejected)]
        assert sum(e.count for e in rejected) == 200 == result.stats.rejected_inputs
        assert len(rejected) <= BURST + 1 + 6, "at most a burst, then one aggregate per second"
        again = tmp_path / "again.mcap"  # counted rejections replay from the log like single ones
        record(config, 1, out=again, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id,
               inputs=LogInputSource(inputs_from_log(events)))
        assert again.read_bytes() == out.read_bytes()
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)
