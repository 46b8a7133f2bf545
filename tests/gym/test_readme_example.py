"""The README's Gymnasium example runs as shown and leaves a log that replays exactly."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from mhbp.paths import REPO_ROOT
from recorders.reader import read_events
from tests.harness import invoke

pytestmark = pytest.mark.mujoco


def test_the_readme_gymnasium_example_runs_and_its_log_replays(tmp_path: Path) -> None:
    readme = (REPO_ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Gymnasium and Stable-Baselines3", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    here = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(code, "README.md (Gymnasium example)", "exec"), {})  # the project's own README, not input
    finally:
        os.chdir(here)
    logs = sorted((tmp_path / "gym-logs").glob("*.mcap"))
    assert len(logs) == 1
    events, status = read_events(logs[0])
    assert status.complete and events[0].seed == 3
    replayed = invoke("replay", str(logs[0]), "-q")
    assert replayed.code == 0, replayed.output
    assert f"all {len(events)} events equal the log's" in replayed.output
