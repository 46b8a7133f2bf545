"""Messages a careless user meets (issue 22, items 13-16 and 19): each names what was wrong and the fix.

13. A non-finite config value says "finite" (in a file and in ``--set``).
14. ``--body`` at a device, a FIFO or a directory says what is there, not "not found".
15. ``mhbp tutor reward -10`` is a reward of -10, not an unknown option "-1".
16. A damaged announce file of another recording does not block ``tutor reward --run LIVE``.
19. ``--foxglove-port 80`` is refused (the hint says 1024-65535).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from mhbp.run.tutor import TutorServer
from mhbp.run.tutor_protocol import TutorReward
from tests.harness import invoke, run, wait_until


@pytest.mark.parametrize("how", ["file", "set"])
@pytest.mark.parametrize("value", ["inf", "nan", "-inf"])
def test_a_non_finite_number_is_called_finite(tmp_path: Path, how: str, value: str) -> None:
    if how == "file":
        config = tmp_path / "bad.toml"
        config.write_text(f'extends = "experiment-09"\n[decision]\ncost_per_step = {value}\n')
        result = invoke("record", config, "-o", tmp_path / "r.mcap")
    else:
        result = invoke("record", "experiment-09", "--set", f"decision.cost_per_step={value}", "-o", tmp_path / "r.mcap")
    line = result.one_error_line()
    assert "cost_per_step must be a finite number" in line and value in line, line
    assert not any(tmp_path.glob("r.mcap*"))


@pytest.mark.parametrize("kind", ["device", "fifo", "directory"])
def test_a_body_that_is_not_a_file_says_what_it_is(tmp_path: Path, kind: str) -> None:
    if kind == "device":
        body, words = Path("/dev/zero"), "a character device"
    elif kind == "fifo":
        body, words = tmp_path / "pipe", "a FIFO"
        os.mkfifo(body)
    else:
        body, words = tmp_path, "a directory"
    line = invoke("body", "info", "--body", body).one_error_line()
    assert f"body '{body}' is {words}" in line and "not found" not in line, line


def test_a_negative_reward_is_a_value_not_an_option(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    with TutorServer("negative") as server:
        sent = invoke("tutor", "reward", "-10", "--note", "too far", env={"XDG_DATA_HOME": str(tmp_path)})
        assert sent.code == 0, sent.output
        assert "sent -10 to run negative" in sent.out
        items: list = []
        wait_until(lambda: items.extend(server.poll(0)) or items, "the reward queued")
        assert items == [TutorReward(-10.0, "too far")]


def test_a_damaged_announce_file_of_another_recording_is_skipped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path))
    with TutorServer("live") as server:
        damaged = server.announce.with_name("other.999.json")
        damaged.write_text("{not json")
        sent = invoke("tutor", "reward", "3", "--run", "live", env={"XDG_DATA_HOME": str(tmp_path)})
        assert sent.code == 0, sent.output
        assert "sent +3 to run live" in sent.out
        assert f"warning: skipped cannot read the tutor file {damaged}" in sent.err
        assert damaged.read_text() == "{not json", "another recording's file is left alone"


@pytest.mark.parametrize("port", ["80", "1023", "70000"])
def test_a_privileged_or_impossible_foxglove_port_is_refused(tmp_path: Path, port: str) -> None:
    result = run("record", "experiment-09", "--sim-seconds", "1", "--graph", "none", "--foxglove", "--foxglove-port", port,
                 "-o", tmp_path / "r.mcap")
    line = result.one_error_line()
    assert f"--foxglove-port {port}" in line and "1024-65535" in line, line
    assert not any(tmp_path.glob("r.mcap*"))
