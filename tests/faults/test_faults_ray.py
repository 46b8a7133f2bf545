"""A sweep on a local Ray keeps Ray's secrets and session files to its user, and leaves no session
folder behind (issue 22 item 8: the token was 0644 in a 0755 folder, /tmp/ray 0777 and piling up)."""

from __future__ import annotations

import json
import shutil
import stat
import tempfile
from pathlib import Path

import pytest

from mhbp.sweep.execute import private_token
from tests.harness import console

pytestmark = [pytest.mark.mujoco, pytest.mark.slow]


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_a_sweep_on_ray_makes_its_token_user_only_and_cleans_up_its_session(tmp_path: Path) -> None:
    home = tmp_path / "home"
    home.mkdir()
    tmp = Path(tempfile.mkdtemp(prefix="t", dir="/tmp"))  # short: Ray's socket paths go under it
    out = tmp_path / "sweep"
    done = console("sweep", "experiment-09", "--seeds", "0-1", "--sim-seconds", "3", "--graph", "none", "--workers", "2",
                   "-o", out, "-q", env={"HOME": str(home), "TMPDIR": str(tmp)}, timeout=300)
    assert done.code == 0, done.err
    assert [t["status"] for t in json.loads((out / "sweep.json").read_text())["tasks"]] == ["done", "done"]
    token = home / ".ray" / "auth_token"
    assert _mode(token) == 0o600 and _mode(token.parent) == 0o700
    assert len(token.read_text()) == 64
    try:
        assert list(tmp.iterdir()) == [], "the sweep's Ray session folder is removed after it"
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def test_an_existing_token_is_made_user_only_and_kept(tmp_path: Path) -> None:
    token = tmp_path / ".ray" / "auth_token"
    token.parent.mkdir(mode=0o755)
    token.write_text("f" * 64)
    token.chmod(0o644)
    assert private_token(token) == token
    assert token.read_text() == "f" * 64 and _mode(token) == 0o600 and _mode(token.parent) == 0o700
    fresh = private_token(tmp_path / "new" / "auth_token")
    assert _mode(fresh) == 0o600 and len(fresh.read_text()) == 64 and fresh.read_text() != "f" * 64


def test_a_long_temporary_folder_is_not_where_the_session_goes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from mhbp.sweep import execute

    long = tmp_path / ("x" * 80)
    long.mkdir()
    monkeypatch.setattr(execute.tempfile, "tempdir", str(long))
    with execute.private_temp_dir() as folder:
        assert Path(folder).parent == Path("/tmp") and _mode(Path(folder)) == 0o700
    assert not Path(folder).exists()
