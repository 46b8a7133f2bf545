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
import socket
from pathlib import Path

import pytest

from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES
from mhbp.errors import MhbpError
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, InputRejected
from recorders.reader import open_log, read_events
from tests.harness import neo4j_env, run, spawn
from tests.factories.tutor_socket import exchange as _raw


def _tutor_dir(home: Path) -> Path:
    """Where recordings announce themselves (one file per recording, ``<run id>.<pid>.json``)."""
    return home / "mhbp" / "tutor"


def _announced(home: Path) -> list[Path]:
    folder = _tutor_dir(home)
    return sorted(folder.glob("*.json")) if folder.is_dir() else []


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
def test_tutor_with_no_recording_or_a_bad_number(tmp_path: Path, args: list[str], needle: str) -> None:
    result = run("tutor", *args, env={"XDG_DATA_HOME": str(tmp_path)})
    line = result.one_error_line()
    assert needle in line, line
    if "listening" in needle:
        assert str(_tutor_dir(tmp_path)) in line, "names the folder it looked in"
    assert not (tmp_path / "mhbp").exists(), "the client creates nothing"


def test_tutor_with_a_stale_or_broken_announce_file(tmp_path: Path) -> None:
    announce = _tutor_dir(tmp_path) / "gone-run.4242.json"
    announce.parent.mkdir(parents=True)
    with socket.socket() as sock:  # a port that was just free: the recording that wrote the file is gone
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    announce.write_text(json.dumps({"run_id": "gone-run", "host": "127.0.0.1", "port": port, "token": "t"}))
    line = run("tutor", "reward", "5", env={"XDG_DATA_HOME": str(tmp_path)}).one_error_line()
    assert f"127.0.0.1:{port} (run gone-run) does not answer" in line
    announce.write_text("{half a json")
    line = run("tutor", "reward", "5", env={"XDG_DATA_HOME": str(tmp_path)}).one_error_line()
    assert f"cannot read the tutor file {announce}" in line


@pytest.mark.mujoco  # a real recording in a child process
def test_a_recording_survives_bad_tutor_messages_and_logs_them(
    tmp_path: Path, neo4j_settings, neo4j_driver
) -> None:
    home, out = tmp_path / "home", tmp_path / "tutored.mcap"
    partial = tmp_path / "tutored.mcap.partial"
    run_id = None

    def logged(kind: str) -> int:
        """How many ``kind`` events are in the partial log's flushed chunks so far."""
        try:
            return open_log(partial).status().kinds.get(kind, 0)
        except MhbpError:  # not yet a first whole chunk
            return 0

    with spawn("record", "baseline", "--tutor", "human", "--realtime", "--sim-seconds", "300", "--seed", "4242",
               "-q", "-o", out, cwd=tmp_path, env={**neo4j_env(neo4j_settings), "XDG_DATA_HOME": str(home)}) as record:
        try:
            record.wait_for(lambda: _announced(home), "announce file (written once the tutor socket listens)")
            [announce] = _announced(home)
            assert announce.name == f"{json.loads(announce.read_text())['run_id']}.{record.proc.pid}.json"
            info = json.loads(announce.read_text())
            run_id, port = info["run_id"], info["port"]
            tutor_env = {"XDG_DATA_HOME": str(home)}

            sent = run("tutor", "reward", "+10", "--note", "good arm", env=tutor_env)
            assert sent.code == 0 and f"sent +10 to run {run_id}" in sent.out, sent.err
            too_big = run("tutor", "reward", "5000", env=tutor_env).one_error_line()
            assert "the recording refused the message: malformed message: 'value' must be finite and within ±1000" in too_big
            long_note = run("tutor", "penalty", "1", "--note", "x" * 300, env=tutor_env).one_error_line()
            assert "'note' must be printable text of at most 200 chars" in long_note
            # far over the cap: the recorder reads up to the cap, answers, and drains the rest (no reset)
            assert "oversized" in _raw(port, b"y" * (50 * MAX_MESSAGE_BYTES))["error"]
            assert "unauthenticated" in _raw(port, json.dumps({"token": "guess", "type": "reward", "value": 1}).encode())["error"]
            assert "not JSON" in _raw(port, b"__import__('os').system('true')\n")["error"]
            assert record.proc.poll() is None, "the recording is still running after the bad messages"

            record.wait_for(lambda: logged("input_rejected") == 5 and logged("feedback_given") >= 1,
                            "five InputRejected and the reward in the log (chunks flush each simulated second)")
            record.interrupt()  # Ctrl-C: the run ends cleanly with a complete log
            done = record.finish()
        finally:
            if run_id is not None:
                record.kill()
                record.finish()
                graph_drop(neo4j_driver, neo4j_settings.database, run_id)
    assert done.code == 130, done.err
    assert "Traceback" not in done.err
    assert "rejected 5 tutor message(s)" in done.out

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
    assert not _announced(home), "the announce file goes away with the recording"
    assert open_log(out).header.run_id == run_id
    assert sorted(os.listdir(tmp_path)) == ["home", "tutored.mcap"], "no .partial left"
