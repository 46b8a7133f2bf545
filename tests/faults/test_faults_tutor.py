"""Bad tutor input through the real entry points: ``mhbp tutor reward|penalty`` with no recording,
a stale or unreadable announce file, a value that is not a finite number — one ``error:`` line and
a non-zero exit; and a running ``mhbp record --tutor human`` (a real process) that receives
out-of-range, oversized, unauthenticated and malformed messages keeps running, answers each with
its reason, logs each as ``InputRejected`` and applies only the good reward (then Ctrl-C ends it
with a complete log).

(``tests/run/test_tutor_protocol.py`` checks the message parser case by case and the server in
process; ``tests/run/test_record_tutor.py`` a tutored recording through the Python API.)
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest

from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES
from mhbp.errors import MhbpError
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, InputRejected
from recorders.reader import open_log, read_events
from tests.faults.fault_cli import CONSOLE_SCRIPT, MhbpRunner, base_env, neo4j_env, shared_runner


@pytest.fixture(scope="module")
def mhbp() -> MhbpRunner:
    return shared_runner()


def _announce(home: Path) -> Path:
    return home / "mhbp" / "tutor" / "current.json"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["reward", "10"], "no recording is listening for a tutor"),
        (["reward", "ten"], "reward 'ten' is not a number"),
        (["reward", "nan"], "reward 'nan' must be a finite number"),
        (["penalty", "inf"], "reward 'inf' must be a finite number"),
        (["reward", "1e999"], "must be a finite number"),
    ],
)
def test_tutor_with_no_recording_or_a_bad_number(mhbp: MhbpRunner, tmp_path: Path, args: list[str], needle: str) -> None:
    result = mhbp("tutor", *args, env={"XDG_DATA_HOME": str(tmp_path)})
    line = result.one_error_line()
    assert needle in line, line
    if "listening" in needle:
        assert str(_announce(tmp_path)) in line, "names the file it looked for"
    assert not (tmp_path / "mhbp").exists(), "the client creates nothing"


def test_tutor_with_a_stale_or_broken_announce_file(mhbp: MhbpRunner, tmp_path: Path) -> None:
    announce = _announce(tmp_path)
    announce.parent.mkdir(parents=True)
    with socket.socket() as sock:  # a port that was just free: the recording that wrote the file is gone
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    announce.write_text(json.dumps({"run_id": "gone-run", "host": "127.0.0.1", "port": port, "token": "t"}))
    line = mhbp("tutor", "reward", "5", env={"XDG_DATA_HOME": str(tmp_path)}).one_error_line()
    assert f"127.0.0.1:{port} (run gone-run) does not answer" in line
    announce.write_text("{half a json")
    line = mhbp("tutor", "reward", "5", env={"XDG_DATA_HOME": str(tmp_path)}).one_error_line()
    assert f"cannot read the tutor file {announce}" in line


def _raw(port: int, data: bytes) -> dict:
    with socket.create_connection(("127.0.0.1", port), timeout=10) as conn:
        conn.sendall(data)
        conn.shutdown(socket.SHUT_WR)
        reply = b""
        while chunk := conn.recv(4096):
            reply += chunk
    return json.loads(reply)


@pytest.mark.mujoco  # a real recording in a child process
def test_a_recording_survives_bad_tutor_messages_and_logs_them(
    mhbp: MhbpRunner, tmp_path: Path, neo4j_settings, neo4j_driver
) -> None:
    home, out = tmp_path / "home", tmp_path / "tutored.mcap"
    env = {**base_env(), **neo4j_env(neo4j_settings), "XDG_DATA_HOME": str(home)}
    record = subprocess.Popen(
        [str(CONSOLE_SCRIPT), "record", "baseline", "--tutor", "human", "--realtime", "--sim-seconds", "300",
         "--seed", "4242", "-q", "-o", str(out)],
        cwd=tmp_path, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    run_id = None
    try:
        announce = _announce(home)
        for _ in range(600):  # the recording announces itself once its socket listens (imports take a while)
            if announce.exists() or record.poll() is not None:
                break
            time.sleep(0.1)
        assert announce.exists(), record.communicate(timeout=60)
        info = json.loads(announce.read_text())
        run_id, port = info["run_id"], info["port"]
        tutor_env = {"XDG_DATA_HOME": str(home)}

        sent = mhbp("tutor", "reward", "+10", "--note", "good arm", env=tutor_env)
        assert sent.code == 0 and f"sent +10 to run {run_id}" in sent.out, sent.err
        too_big = mhbp("tutor", "reward", "5000", env=tutor_env).one_error_line()
        assert "the recording refused the message: malformed message: 'value' must be finite and within ±1000" in too_big
        long_note = mhbp("tutor", "penalty", "1", "--note", "x" * 300, env=tutor_env).one_error_line()
        assert "'note' must be printable text of at most 200 chars" in long_note
        # one byte over the cap (the recorder reads no further, so a bigger message would be reset unanswered)
        assert "oversized" in _raw(port, b"y" * (MAX_MESSAGE_BYTES + 1))["error"]
        assert "unauthenticated" in _raw(port, json.dumps({"token": "guess", "type": "reward", "value": 1}).encode())["error"]
        assert "not JSON" in _raw(port, b"__import__('os').system('true')\n")["error"]
        assert record.poll() is None, "the recording is still running after the bad messages"

        partial = tmp_path / "tutored.mcap.partial"
        for _ in range(300):  # until all six inputs are in the log's flushed chunks (1 s of simulation each)
            try:
                kinds = open_log(partial).status().kinds
            except MhbpError:  # not yet a first whole chunk
                kinds = {}
            if kinds.get("input_rejected", 0) == 5 and kinds.get("feedback_given", 0) >= 1:
                break
            time.sleep(0.1)
        record.send_signal(signal.SIGINT)  # Ctrl-C: the run ends cleanly with a complete log
        stdout, stderr = record.communicate(timeout=120)
        assert record.returncode == 130, stderr
        assert "Traceback" not in stderr
        assert "rejected 5 tutor message(s)" in stdout
    finally:
        if record.poll() is None:
            record.kill()
            record.wait()
        if run_id is not None:
            graph_drop(neo4j_driver, neo4j_settings.database, run_id)

    events, status = read_events(out)
    assert status.complete and status.ended == "interrupted"
    rewards = [(e.value, e.source, e.note) for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
    assert rewards == [(10.0, "tutor", "good arm")]
    reasons = [e.reason for e in events if isinstance(e, InputRejected)]
    assert [r.split(":")[0] for r in reasons] == [
        "malformed message", "malformed message", "oversized message", "unauthenticated message", "malformed message",
    ], reasons
    assert "'value'" in reasons[0] and "'note'" in reasons[1] and "not JSON" in reasons[4]
    assert all("guess" not in r and "import" not in r for r in reasons), "reasons never echo the message"
    assert [e.size for e in events if isinstance(e, InputRejected)][2] == MAX_MESSAGE_BYTES + 1
    assert not _announce(home).exists(), "the announce file goes away with the recording"
    assert open_log(out).header.run_id == run_id
    assert sorted(os.listdir(tmp_path)) == ["home", "tutored.mcap"], "no .partial left"
