"""``mhbp sweep`` as a user runs it: the console script in the background, stopped with Ctrl-C."""

from __future__ import annotations

import json
import uuid

import pytest

from recorders.reader import open_log
from tests.harness import run, spawn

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


def test_a_sweep_without_a_graph_needs_no_server_and_a_second_sweep_into_its_folder_is_refused(tmp_path) -> None:
    """``--graph none``: no task opens Neo4j (the children's NEO4J_URI points at a closed port). A second
    sweep into the same folder while the first runs (``--resume`` or not) is refused in one line, so it
    cannot rewrite the first one's manifest; ``--workers`` beyond the CPU count is capped with a note."""
    out = tmp_path / "sweep"
    args = ("sweep", "experiment-09", "--seeds", "0-1", "--sim-seconds", "20", "--graph", "none", "-o", out, "-q")
    with spawn(*args, "--workers", "64") as child:
        child.wait_for(lambda: (out / "sweep.json").exists(), "the sweep's manifest")
        second = run(*args, "--resume")
        done = child.finish()
    line = second.one_error_line()
    assert f"{out} is in use by another sweep running right now" in line and "--resume" in line, line
    assert done.code == 0, done.err
    assert "note: --workers 64 is more than the" in done.output
    doc = json.loads((out / "sweep.json").read_text())
    assert [t["status"] for t in doc["tasks"]] == ["done", "done"], doc["tasks"]
    solo = tmp_path / "solo.mcap"
    assert run("record", "experiment-09", "--seed", "0", "--sim-seconds", "20", "--graph", "none", "-q", "-o", solo).code == 0
    assert (out / doc["tasks"][0]["log"]).read_bytes() == solo.read_bytes(), "a task's log is a solo run's"
