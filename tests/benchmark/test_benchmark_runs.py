"""``mhbp benchmark learning`` end to end on real MuJoCo: the smoke tier of the oracle and the
random walker writes one log per run and the three outputs, ``--resume`` reuses the logs, Ray
workers record the same bytes as this process, Ctrl-C stops cleanly.

The smoke tier takes about 16 s of CPU (6 runs of 3 simulated minutes), so it is not marked slow:
it is the CI smoke test. Its seeds are this session's own (random, printed on failure): every
recording takes a lease on its run id in the shared Neo4j, and another engineer running these
tests at the same moment records the same run ids only if they drew the same seeds.
"""

from __future__ import annotations

import json
import shutil
import uuid
from pathlib import Path

import pytest

from recorders.reader import open_log
from tests.harness import invoke, spawn

pytestmark = [pytest.mark.mujoco, pytest.mark.timeout(900)]

BASE_SEED = 1000 + uuid.uuid4().int % 1_000_000
SEEDS = f"{BASE_SEED}-{BASE_SEED + 2}"
SMOKE = ("benchmark", "learning", "--tier", "smoke", "--agents", "oracle,random-walk", "--seeds", SEEDS, "-q")


def _logs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.mcap"))}


@pytest.fixture(scope="module")
def smoke(tmp_path_factory, neo4j_settings) -> Path:
    """The smoke tier (3 seeds × 3 simulated minutes) of oracle and random-walk, in this process."""
    out = tmp_path_factory.mktemp("bench") / "smoke"
    result = invoke(*SMOKE, "-o", out)
    assert result.code == 0, f"seeds {SEEDS}: {result.output}"
    return out


def test_the_smoke_tier_writes_one_log_per_run_and_the_three_outputs(smoke: Path) -> None:
    names = sorted(p.name for p in smoke.iterdir())
    logs = [n for n in names if n.endswith(".mcap")]
    assert len(logs) == 6 and {"sweep.json", "summary.json", "summary.md", "curves.png"} <= set(names)
    assert not [n for n in names if n.endswith((".partial", ".tmp")) or n.startswith(".")]
    doc = json.loads((smoke / "summary.json").read_text())
    assert doc["task"] == "arm-over-head" and doc["tier"] == "smoke" and doc["minutes"] == 3.0
    assert doc["seeds"] == [BASE_SEED, BASE_SEED + 1, BASE_SEED + 2]
    oracle, walker = doc["agents"]["oracle"], doc["agents"]["random-walk"]
    assert oracle["final"] >= 0.95 and oracle["auc"] >= 0.95, f"seeds {SEEDS}: {oracle}"
    assert oracle["final_ci"][0] >= 0.9 and oracle["seeds_final_at_least_085"] == 3
    assert oracle["episodes_to_80"] == 5  # the earliest a window of 5 allows
    for seed in map(str, doc["seeds"]):
        assert oracle["per_seed"][seed]["episodes"] == 9  # 3 minutes of 20 s episodes, every one complete
    assert walker["auc"] < 0.8 and walker["auc_ci"][0] <= walker["auc"] <= walker["auc_ci"][1], f"seeds {SEEDS}: {walker}"
    assert "vs_control" not in oracle and "vs_control" not in walker  # control did not run
    assert len(oracle["curve"]["mean"]) == 3
    md = (smoke / "summary.md").read_text()
    assert "| oracle | 3 |" in md
    assert "| random-walk | 3 |" in md and "(curves.png)" in md
    assert (smoke / "curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    sweep = json.loads((smoke / "sweep.json").read_text())
    assert sorted(t["set"]["agent"] for t in sweep["tasks"]) == ["oracle"] * 3 + ["random-walk"] * 3
    assert sorted(t["log"] for t in sweep["tasks"]) == logs and {t["status"] for t in sweep["tasks"]} == {"done"}
    for log in logs:
        assert open_log(smoke / log).status().ended == "completed"


def test_resume_reuses_the_logs_and_writes_the_same_summary(smoke: Path) -> None:
    before = _logs(smoke)
    stamps = {p.name: p.stat().st_mtime_ns for p in smoke.glob("*.mcap")}
    summary = (smoke / "summary.json").read_bytes()
    line = invoke(*SMOKE, "-o", smoke).one_error_line()
    assert "is not empty" in line and "--resume" in line and "--force" in line
    result = invoke(*SMOKE, "-o", smoke, "--resume")
    assert result.code == 0, result.output
    assert "resuming: 6 of 6 task(s) already have a complete log" in result.output
    assert "(6 kept from an earlier run)" in result.output
    assert _logs(smoke) == before
    assert {p.name: p.stat().st_mtime_ns for p in smoke.glob("*.mcap")} == stamps, "no log was rewritten"
    assert (smoke / "summary.json").read_bytes() == summary
    assert all(t["reused"] for t in json.loads((smoke / "sweep.json").read_text())["tasks"])


@pytest.mark.slow
def test_ray_workers_record_the_same_logs_as_in_process(smoke: Path, tmp_path: Path) -> None:
    """--force on a copy records everything again, on two Ray workers: byte for byte the same logs and outputs."""
    copy = tmp_path / "again"
    shutil.copytree(smoke, copy)
    (copy / "notes.txt").write_text("kept\n")
    result = invoke(*SMOKE, "-o", copy, "--force", "--workers", 2)
    assert result.code == 0, result.output
    assert "ray: local, 2 CPU(s)" in result.output and "(0 kept from an earlier run)" in result.output
    assert _logs(copy) == _logs(smoke)
    for name in ("summary.json", "summary.md", "curves.png"):
        assert (copy / name).read_bytes() == (smoke / name).read_bytes(), name
    assert (copy / "notes.txt").read_text() == "kept\n", "--force deletes only the benchmark's files"


@pytest.mark.slow
def test_ctrl_c_in_process_stops_after_the_running_recording_and_resume_finishes(tmp_path: Path, neo4j_env) -> None:
    out = tmp_path / "stopped"
    seeds = f"{BASE_SEED + 10}-{BASE_SEED + 12}"
    args = ("benchmark", "learning", "--agents", "oracle,random-walk", "--seeds", seeds, "--minutes", 1, "-o", out, "-q")
    with spawn(*args, env=neo4j_env) as child:
        child.wait_for(lambda: any(out.glob("*.mcap")), "finished run", timeout=600)
        child.interrupt()
        result = child.finish()
    assert result.code == 130, result.err
    assert result.err_lines[-1].startswith("error: benchmark interrupted:") and f"--resume -o {out}" in result.err_lines[-1]
    doc = json.loads((out / "sweep.json").read_text())
    done = [t for t in doc["tasks"] if t["status"] == "done"]
    assert 1 <= len(done) < 6 and {t["status"] for t in doc["tasks"]} <= {"done", "interrupted", "pending"}
    assert not (out / "summary.json").exists(), "no results from half a benchmark"
    for task in done:
        assert open_log(out / task["log"]).status().ended == "completed"
    resumed = invoke(*args, "--resume")
    assert resumed.code == 0, resumed.output
    assert f"({len(done)} kept from an earlier run)" in resumed.output
    assert sorted(json.loads((out / "summary.json").read_text())["agents"]) == ["oracle", "random-walk"]
