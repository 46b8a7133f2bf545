"""The output claim (``mhbp.outputs``) on real files, FIFOs, sockets, device nodes and locks: what
it refuses, what it leaves untouched, and that a claim excludes a second one until it is released.
(The commands that use it are driven end to end in ``tests/faults/test_faults_outputs.py``.)"""

from __future__ import annotations

import os
import socket
import stat
from pathlib import Path

import pytest

from mhbp.errors import LogError, MhbpError
from mhbp.outputs import claim_folder, claim_output, hidden_partial, log_partial


def _snapshot(path: Path) -> tuple:
    """What must not change about a path we refuse to write: its kind, inode, device number, link target."""
    st = os.lstat(path)
    target = os.readlink(path) if stat.S_ISLNK(st.st_mode) else None
    return st.st_mode, st.st_ino, st.st_rdev, target


def _specials(tmp_path: Path) -> dict[str, Path]:
    made = {"directory": tmp_path / "dir", "fifo": tmp_path / "fifo", "socket": tmp_path / "sock"}
    made["directory"].mkdir()
    os.mkfifo(made["fifo"])
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(made["socket"]))
    try:
        os.mknod(tmp_path / "null", 0o644 | stat.S_IFCHR, os.makedev(1, 3))
        made["device"] = tmp_path / "null"
    except PermissionError:
        pass  # not root: the device case is covered where mknod is permitted
    return made


def test_a_special_file_or_a_link_to_one_is_refused_and_left_untouched(tmp_path: Path) -> None:
    specials = _specials(tmp_path)
    words = {"directory": "is a directory", "fifo": "is a FIFO", "socket": "is a socket", "device": "is a character device"}
    for kind, path in specials.items():
        link = tmp_path / f"link-to-{kind}"
        link.symlink_to(path)
        for target in (path, link):
            before = _snapshot(target)
            with pytest.raises(LogError, match=words[kind]) as caught:
                claim_output(target, force=True, error=LogError)
            assert "\n" not in str(caught.value)
            assert _snapshot(target) == before, f"{target} changed"
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    with pytest.raises(MhbpError, match="which does not exist"):
        claim_output(dangling, force=True)
    assert not (tmp_path / "nowhere").exists() and dangling.is_symlink()
    assert not [p for p in tmp_path.iterdir() if ".partial" in p.name]


def test_an_existing_file_is_kept_unless_force_and_a_link_is_resolved(tmp_path: Path) -> None:
    real = tmp_path / "real.mcap"
    real.write_bytes(b"the previous log")
    link = tmp_path / "link.mcap"
    link.symlink_to(real)
    for path in (real, link):
        with pytest.raises(MhbpError, match="already exists") as caught:
            claim_output(path)
        assert "--force" in str(caught.value)
    with claim_output(link, force=True) as claim:
        assert claim.path == real and claim.partial == log_partial(real)
        claim.partial.write_bytes(b"the new log")
        claim.commit()
    assert link.is_symlink() and os.readlink(link) == str(real), "the link is still a link"
    assert real.read_bytes() == b"the new log"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.mcap", "real.mcap"]


def test_a_claim_excludes_a_second_until_released(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    first = claim_output(out)
    assert first.partial.exists() and first.partial.stat().st_size == 0
    with pytest.raises(MhbpError, match="is being written by another run right now"):
        claim_output(out)
    with pytest.raises(MhbpError, match="is being written by another run right now"):
        claim_output(out, force=True)  # --force never takes a live run's file
    first.release()
    assert not first.partial.exists(), "an unused claim leaves nothing"
    again = claim_output(out)
    again.release()
    assert list(tmp_path.iterdir()) == []


def test_a_stale_partial_is_refused_kept_and_taken_over_only_with_force(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    partial = log_partial(out)
    partial.write_bytes(b"events a killed recorder flushed")
    with pytest.raises(MhbpError, match="left from an earlier run") as caught:
        claim_output(out, stale_hint=lambda p, o: f"mhbp log recover {p} OUT")
    assert f"mhbp log recover {partial} OUT" in str(caught.value)
    assert partial.read_bytes() == b"events a killed recorder flushed"
    with claim_output(out, force=True) as claim:
        assert claim.partial == partial and partial.stat().st_size == 0
        with pytest.raises(MhbpError, match="is being written by another run"):
            claim_output(out, force=True)


def test_a_video_s_stale_partial_is_replaced_and_a_kept_partial_stays(tmp_path: Path) -> None:
    out = tmp_path / "run.mp4"
    hidden_partial(out).write_bytes(b"half a video")
    with claim_output(out, partial_of=hidden_partial, stale="replace") as claim:
        assert claim.partial.stat().st_size == 0
    assert not hidden_partial(out).exists()
    log = tmp_path / "run.mcap"
    with claim_output(log) as claim:
        claim.partial.write_bytes(b"a crashed run's events")
        claim.keep = True  # a log that started: a crash keeps the readable partial
    assert log_partial(log).read_bytes() == b"a crashed run's events" and not log.exists()


def test_a_missing_folder_is_refused_never_created(tmp_path: Path) -> None:
    with pytest.raises(MhbpError, match="folder .*missing does not exist"):
        claim_output(tmp_path / "missing" / "run.mcap")
    with pytest.raises(MhbpError, match="folder .*missing does not exist"):
        claim_folder(tmp_path / "missing" / "sweep")
    assert list(tmp_path.iterdir()) == []


def test_a_folder_claim_creates_the_folder_and_excludes_a_second(tmp_path: Path) -> None:
    folder = tmp_path / "sweep"
    with claim_folder(folder, what="sweep"):
        assert folder.is_dir()
        with pytest.raises(MhbpError, match="is in use by another sweep running right now"):
            claim_folder(folder, what="sweep")
    claim_folder(folder).release()
    (tmp_path / "file").write_text("x")
    with pytest.raises(MhbpError, match="is a file, not a folder"):
        claim_folder(tmp_path / "file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "sweep"] and not list(folder.iterdir())


def test_what_appears_at_the_output_during_the_run_is_not_replaced(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    claim = claim_output(out)
    claim.partial.write_bytes(b"the finished log")
    out.write_bytes(b"someone else's file")  # written while the run ran
    with pytest.raises(MhbpError, match="appeared at .* during the run") as caught:
        claim.commit()
    claim.release()
    assert str(claim.partial) in str(caught.value)
    assert out.read_bytes() == b"someone else's file" and claim.partial.read_bytes() == b"the finished log"
    forced = claim_output(tmp_path / "other.mcap", force=True)
    os.mkfifo(tmp_path / "other.mcap")
    with pytest.raises(MhbpError, match="a FIFO .* appeared"):
        forced.commit()  # not even --force replaces a special file
    forced.release()
    assert stat.S_ISFIFO(os.lstat(tmp_path / "other.mcap").st_mode)
