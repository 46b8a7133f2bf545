"""``mhbp sweep`` as a user runs it: a real process, Ctrl-C from the terminal (SIGINT to its group)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from recorders.reader import open_log

MHBP = str(Path(sys.executable).with_name("mhbp"))


def test_ctrl_c_stops_cleanly_and_keeps_finished_logs(tmp_path, neo4j_env, neo4j_driver, neo4j_settings) -> None:
    exp = tmp_path / f"sweep-cli-{uuid.uuid4().hex[:8]}.toml"  # run ids of this test alone
    exp.write_text('extends = "experiment-11"\n', encoding="utf-8")
    out = tmp_path / "sweep"
    env = {**os.environ, **neo4j_env, "_TYPER_FORCE_DISABLE_TERMINAL": "1"}
    proc = subprocess.Popen(
        [MHBP, "sweep", str(exp), "--seeds", "0-5", "--sim-seconds", "40", "-o", str(out), "--workers", "2", "-q"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 100
        while not list(out.glob("*.mcap")):  # wait for the first finished task (a synchronisation)
            if proc.poll() is not None:
                pytest.fail(f"the sweep ended ({proc.returncode}) before a task finished: {proc.stderr.read()}")
            if time.monotonic() > deadline:
                pytest.fail("no task finished in 100 s")
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in a terminal does
        stdout, stderr = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, stderr
    assert stderr.strip().splitlines()[-1].startswith("error: sweep interrupted:")
    assert "--resume" in stderr
    doc = json.loads((out / "sweep.json").read_text())
    done = [t for t in doc["tasks"] if t["status"] == "done"]
    assert 1 <= len(done) < 6
    assert {t["status"] for t in doc["tasks"]} <= {"done", "interrupted", "pending"}, [(t["status"], t["error"]) for t in doc["tasks"]]
    assert sorted(p.name for p in out.glob("*.mcap")) == sorted(t["log"] for t in done)
    for task in done:
        status = open_log(out / task["log"]).status()
        assert status.complete and status.ended == "completed"
    assert not [p for p in out.iterdir() if p.name.startswith(".") or p.name.endswith(".tmp")]
    from projections.fingerprint import graph_drop

    for task in doc["tasks"]:
        graph_drop(neo4j_driver, neo4j_settings.database, task["run_id"])
