"""``mhbp sweep`` as a user runs it: the console script in the background, stopped with Ctrl-C."""

from __future__ import annotations

import json
import uuid

import pytest

from recorders.reader import open_log
from tests.harness import spawn

pytestmark = [pytest.mark.slow, pytest.mark.mujoco, pytest.mark.timeout(600)]  # Ray's start-up and whole recordings (MuJoCo in a child)


def test_ctrl_c_stops_cleanly_and_keeps_finished_logs(tmp_path, neo4j_env, neo4j_driver, neo4j_settings) -> None:
    exp = tmp_path / f"sweep-cli-{uuid.uuid4().hex[:8]}.toml"  # run ids of this test alone
    exp.write_text('extends = "experiment-11"\n', encoding="utf-8")
    out = tmp_path / "sweep"
    with spawn("sweep", exp, "--seeds", "0-5", "--sim-seconds", "40", "-o", out, "--workers", "2", "-q", env=neo4j_env) as child:
        child.wait_for(lambda: any(out.glob("*.mcap")), "finished task", timeout=300)
        child.interrupt()
        result = child.finish()
    assert result.code == 130, result.err
    assert result.err_lines[-1].startswith("error: sweep interrupted:") and "--resume" in result.err_lines[-1]
    doc = json.loads((out / "sweep.json").read_text())
    statuses = [(t["status"], t["error"]) for t in doc["tasks"]]
    done = [t for t in doc["tasks"] if t["status"] == "done"]
    assert 1 <= len(done) < 6, statuses
    assert {t["status"] for t in doc["tasks"]} <= {"done", "interrupted", "pending"}, statuses
    assert sorted(p.name for p in out.glob("*.mcap")) == sorted(t["log"] for t in done)
    for task in done:
        status = open_log(out / task["log"]).status()
        assert status.complete and status.ended == "completed"
    for task in doc["tasks"]:
        if task["status"] == "interrupted" and (out / f"{task['log']}.partial").exists():
            assert open_log(out / f"{task['log']}.partial").status().ended == "interrupted"
    assert not [p for p in out.iterdir() if p.name.startswith(".") or p.name.endswith(".tmp")]
    from projections.fingerprint import graph_drop

    for task in doc["tasks"]:
        graph_drop(neo4j_driver, neo4j_settings.database, task["run_id"])
