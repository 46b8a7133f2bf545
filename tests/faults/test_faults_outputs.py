"""What ``-o`` may point at, through the real ``mhbp`` entry point (issue 22 items 1-3): a special
file (FIFO, directory, socket, device node) or a symlink to one is refused in one line and left
exactly as it was; an existing output is kept unless ``--force``; two recordings into one path at
once — one is refused, the other's log is a solo run's; a stale ``LOG.partial`` of a killed
recorder is refused and kept until ``--force``. No Neo4j anywhere (the children's ``NEO4J_URI``
points at a closed port, see ``tests/harness.py``): ``--graph none``, and render/export need none.
"""

from __future__ import annotations

import os
import socket
import stat
from collections.abc import Callable
from pathlib import Path

import pytest

from mhbp.errors import MhbpError
from mhbp.outputs import claim_output, hidden_partial
from mhbp.paths import LOGS_DIR
from recorders.reader import read_events
from tests.harness import run, spawn, wait_until

pytestmark = pytest.mark.mujoco  # children record, replay and render a simulated body

LOG = LOGS_DIR / "experiment-09.mcap"
COMMANDS: dict[str, Callable[[Path], list[object]]] = {
    "record": lambda out: ["record", "experiment-09", "--sim-seconds", "2", "--graph", "none", "-q", "-o", out],
    "render": lambda out: ["render", LOG, "--to", "1", "--size", "64x48", "-q", "-o", out],
    "export": lambda out: ["export", "foxglove", LOG, "--to", "1", "-q", "-o", out],
}
MAGIC = {"record": b"\x89MCAP0\r\n", "render": b"ftyp", "export": b"\x89MCAP0\r\n"}
"""What the real output starts with (an MP4 has its ``ftyp`` box at byte 4)."""


def _snapshot(path: Path) -> tuple:
    st = os.lstat(path)
    return st.st_mode, st.st_ino, st.st_rdev, os.readlink(path) if stat.S_ISLNK(st.st_mode) else None


def _make(kind: str, folder: Path) -> tuple[Path, str]:
    """A special file of ``kind`` in ``folder`` and the words its refusal must hold."""
    path = folder / kind
    if kind == "fifo":
        os.mkfifo(path)
        return path, "is a FIFO (named pipe), not a regular file"
    if kind == "directory":
        path.mkdir()
        return path, "is a directory"
    if kind == "socket":
        with socket.socket(socket.AF_UNIX) as sock:
            sock.bind(str(path))
        return path, "is a socket, not a regular file"
    if kind == "device":
        try:
            os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # a /dev/null of our own
        except PermissionError:
            pytest.skip("mknod of a character device needs root (CAP_MKNOD)")
        return path, "is a character device, not a regular file"
    if kind == "link to a device":
        device, _ = _make("device", folder)
        path.symlink_to(device)
        return path, f"(a symlink to {device}) is a character device"
    if kind == "link to a fifo":
        fifo, _ = _make("fifo", folder)
        path.symlink_to(fifo)
        return path, f"(a symlink to {fifo}) is a FIFO"
    assert kind == "dangling link"
    path.symlink_to(folder / "nowhere")
    return path, "which does not exist: refusing to write through it"


KINDS = ["fifo", "directory", "socket", "device", "link to a device", "link to a fifo", "dangling link"]
CASES = [(c, k) for c in COMMANDS for k in KINDS]


@pytest.mark.parametrize(("command", "kind"), CASES, ids=[f"{c}-{k.replace(' ', '_')}" for c, k in CASES])
def test_a_special_file_as_output_is_refused_in_one_line_and_left_untouched(tmp_path: Path, command: str, kind: str) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    target, words = _make(kind, folder)
    before = {p.name: _snapshot(p) for p in folder.iterdir()}
    result = run(*COMMANDS[command](target), "--force")  # not even --force replaces one
    line = result.one_error_line()
    assert words in line and str(target) in line, line
    assert {p.name: _snapshot(p) for p in folder.iterdir()} == before, "the special file (or its folder) changed"
    assert not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("command", list(COMMANDS))
def test_an_existing_output_is_kept_without_force_and_replaced_with_it(tmp_path: Path, command: str) -> None:
    out = tmp_path / "out.bin"
    out.write_bytes(b"keep me")
    refused = run(*COMMANDS[command](out))
    line = refused.one_error_line()
    assert f"output {out} already exists" in line and "--force" in line, line
    assert out.read_bytes() == b"keep me" and sorted(p.name for p in tmp_path.iterdir()) == ["out.bin"]
    link = tmp_path / "link.bin"
    link.symlink_to(out)  # a symlink is resolved: the file it points at is replaced, the link stays a link
    forced = run(*COMMANDS[command](link), "--force")
    assert forced.code == 0, forced.err
    assert link.is_symlink() and os.readlink(link) == str(out)
    assert MAGIC[command] in out.read_bytes()[:16], out.read_bytes()[:16]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.bin", "out.bin"]


def _flushed(partial: Path) -> int:
    try:
        return len(read_events(partial)[0])
    except (MhbpError, FileNotFoundError):
        return 0


RECORD = ["record", "experiment-09", "--sim-seconds", "60", "--graph", "none", "-q"]


def test_two_recordings_into_one_output_one_is_refused_the_other_equals_a_solo_run(tmp_path: Path) -> None:
    same = tmp_path / "same.mcap"
    partial = Path(f"{same}.partial")
    with spawn(*RECORD, "--seed", "21", "-o", same) as first:
        first.wait_for(partial.exists, "the first recording's claim on its output")
        second = run(*RECORD, "--seed", "22", "-o", same)
        assert first.proc.poll() is None, "the first recording is still running: the refusal was not a finished file"
        done = first.finish()
    line = second.one_error_line()
    assert f"output {same} is being written by another run right now" in line, line
    assert done.code == 0, done.err
    solo = tmp_path / "solo.mcap"
    assert run(*RECORD, "--seed", "21", "-o", solo).code == 0
    assert same.read_bytes() == solo.read_bytes(), "the first recording's log is exactly a solo run's"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["same.mcap", "solo.mcap"]


def test_two_runs_of_one_run_id_into_two_files_without_a_graph_both_equal_a_solo_run(tmp_path: Path) -> None:
    """No graph, so no lease: the run id names nothing shared, and both complete."""
    args = [*RECORD[:3], "40", *RECORD[4:], "--seed", "5", "--run-id", "shared-run"]
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    with spawn(*args, "-o", a) as one, spawn(*args, "-o", b) as two:
        wait_until(lambda: Path(f"{a}.partial").exists() and Path(f"{b}.partial").exists(), "both recordings running")
        assert one.proc.poll() is None and two.proc.poll() is None, "the two recordings overlap"
        done = [one.finish(), two.finish()]
    assert [d.code for d in done] == [0, 0], [d.err for d in done]
    solo = tmp_path / "solo.mcap"
    assert run(*args, "-o", solo).code == 0
    assert a.read_bytes() == b.read_bytes() == solo.read_bytes()
    assert read_events(a)[0][0].run_id == "shared-run"


def test_a_stale_partial_of_a_killed_recorder_is_refused_and_kept_until_force(tmp_path: Path) -> None:
    out = tmp_path / "k.mcap"
    partial = Path(f"{out}.partial")
    with spawn("record", "baseline", "--realtime", "--sim-seconds", "600", "--graph", "none", "-q", "-o", out) as killed:
        killed.wait_for(lambda: _flushed(partial) > 1, "a flushed chunk of events")
        killed.kill()
        killed.finish()
    kept = partial.read_bytes()
    again = run("record", "baseline", "--sim-seconds", "2", "--graph", "none", "-q", "-o", out)
    line = again.one_error_line()
    assert f"{partial} is left from an earlier run into {out} that did not finish" in line, line
    assert f"mhbp log recover {partial} OUT" in line and "--force" in line
    assert partial.read_bytes() == kept and not out.exists(), "nothing of the killed recording is destroyed"
    recovered = run("log", "recover", partial, tmp_path / "recovered.mcap")
    assert recovered.code == 0, recovered.err  # the way out the message names works
    forced = run("record", "baseline", "--sim-seconds", "2", "--graph", "none", "-q", "-o", out, "--force")
    assert forced.code == 0, forced.err
    events, status = read_events(out)
    assert status.complete and events[-1].reason == "completed" and not partial.exists()


@pytest.mark.parametrize("command", ["render", "export"])
def test_a_video_or_export_being_written_is_not_written_again(tmp_path: Path, command: str) -> None:
    """The output of a running render (or export) — its claim held here — is refused to a second one."""
    out = tmp_path / "view.bin"
    with claim_output(out, partial_of=hidden_partial, stale="replace") as claim:
        result = run(*COMMANDS[command](out))
        line = result.one_error_line()
        assert f"output {out} is being written by another run right now" in line, line
        assert claim.partial.exists() and claim.partial.stat().st_size == 0 and not out.exists()
    assert list(tmp_path.iterdir()) == []
