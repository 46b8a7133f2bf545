"""``mhbp sweep`` on a real local Ray with real MuJoCo: 4 short tasks, logs equal to single runs.

One module-scoped sweep (2 workers) is the reference; the other tests compare with it. The
experiment is a test file extending experiment 11 (scripted tutor, decisions) with a name of its
own per session, so the run ids are this session's own in the shared Neo4j (another engineer's
run of these tests at the same time cannot write into the same live graph).
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path

import pytest

from mhbp.sweep import manifest as mf
from mhbp.sweep.run import SweepFailed, SweepInterrupted, run_sweep
from mhbp.sweep.tasks import plan_sweep
from recorders.reader import open_log
from tests.harness import invoke

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]  # Ray workers record whole runs (a minute and more when loaded)

SIM = 4
SETS = ["decision.max_hops=3,5"]
SEEDS = [0, 1]


@pytest.fixture(scope="module")
def experiment(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("exp") / f"sweep-test-{uuid.uuid4().hex[:8]}.toml"
    path.write_text('extends = "experiment-11"\ndescription = "sweep test"\n', encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def plan(experiment):
    return plan_sweep(str(experiment), SEEDS, SETS, sim_seconds=SIM)


@pytest.fixture(scope="module")
def reference(plan, tmp_path_factory, neo4j_driver, neo4j_settings):
    """The sweep with 2 workers: folder → {run id: log bytes}."""
    out = tmp_path_factory.mktemp("sweep") / "two"
    result = run_sweep(plan, out, workers=2, progress=False, echo=lambda _: None)
    yield out, {run_id: mf.log_path(out, run_id).read_bytes() for run_id in result.recorded}
    from projections.fingerprint import graph_drop

    for task in plan.tasks:
        graph_drop(neo4j_driver, neo4j_settings.database, task.run_id)


def _logs(folder: Path) -> dict[str, bytes]:
    return {p.name[: -len(".mcap")]: p.read_bytes() for p in sorted(folder.glob("*.mcap"))}


def test_four_tasks_each_a_complete_log_named_by_its_run_id(plan, reference) -> None:
    out, logs = reference
    assert sorted(logs) == sorted(t.run_id for t in plan.tasks)
    assert len(set(logs.values())) == 4, "every task is its own run"
    doc = json.loads((out / "sweep.json").read_text())
    assert [t["status"] for t in doc["tasks"]] == ["done"] * 4
    for task, entry in zip(plan.tasks, doc["tasks"]):
        assert entry["run_id"] == task.run_id and entry["seed"] == task.seed
        assert entry["set"] == {"decision.max_hops": dict(task.sets)["decision.max_hops"]}
        assert {"key": "decision.max_hops", "base": plan.base.decision.max_hops, "task": entry["set"]["decision.max_hops"]} in entry["config_diff"]
        assert entry["sha256"] == mf.file_sha256(out / entry["log"])
        assert entry["wall_seconds"] > 0 and entry["sim_seconds"] == pytest.approx(SIM)
        reader = open_log(out / entry["log"])
        assert reader.status().complete and reader.status().ended == "completed"
        assert reader.header.run_id == task.run_id and reader.header.seed == task.seed
    assert not [p for p in out.iterdir() if p.name.endswith((".tmp", ".partial"))]


def test_logs_equal_single_mhbp_record_runs(plan, reference, experiment, tmp_path) -> None:
    _, logs = reference
    for task in plan.tasks:
        single = tmp_path / f"{task.run_id}.mcap"
        sets = [a for k, v in task.sets for a in ("--set", f"{k}={v}")]
        result = invoke("record", experiment, "--seed", task.seed, "--sim-seconds", SIM, *sets, "-o", single, "-q")
        assert result.code == 0, result.output
        assert single.read_bytes() == logs[task.run_id], f"{task.label()}: the sweep's log differs from mhbp record's"


def test_one_worker_in_reverse_order_gives_the_same_bytes(plan, reference, tmp_path) -> None:
    _, logs = reference
    out = tmp_path / "one"
    result = run_sweep(plan, out, workers=1, progress=False, echo=lambda _: None, order=[3, 2, 1, 0])
    assert result.recorded == [plan.tasks[i].run_id for i in (3, 2, 1, 0)], "submitted in the order asked"
    assert _logs(out) == logs


def test_in_process_without_a_graph_gives_the_same_bytes(plan, reference, tmp_path) -> None:
    """No Ray and no Neo4j graph (``graph="none"``: what ``mhbp benchmark learning --workers 1`` runs):
    the same logs, and the manifest says where they ran."""
    _, logs = reference
    out = tmp_path / "inproc"
    lines: list[str] = []
    result = run_sweep(plan, out, workers=1, progress=False, echo=lines.append, in_process=True, graph="none")
    assert result.ray is not None and result.ray.address == "in-process"
    assert result.recorded == [t.run_id for t in plan.tasks]
    assert _logs(out) == logs
    assert any(line.startswith("in this process, one at a time: 4 task(s)") for line in lines)
    with pytest.raises(Exception, match="one at a time"):
        run_sweep(plan, tmp_path / "never", workers=2, progress=False, echo=lambda _: None, in_process=True)
    assert not (tmp_path / "never").exists()


def test_an_interrupted_sweep_resumes_and_records_only_the_missing_tasks(plan, reference, tmp_path) -> None:
    _, logs = reference
    out = tmp_path / "resumed"
    with pytest.raises(SweepInterrupted, match="--resume"):
        run_sweep(plan, out, workers=2, progress=False, echo=lambda _: None, stop=lambda: any(out.glob("*.mcap")))
    first = _logs(out)
    assert 1 <= len(first) < 4
    for run_id, data in first.items():  # what was kept is complete and right
        assert data == logs[run_id]
    assert not list(out.glob("*.tmp*")) and not list(out.glob(".*"))
    doc = json.loads((out / "sweep.json").read_text())
    statuses = {t["run_id"]: t["status"] for t in doc["tasks"]}
    assert {r for r, s in statuses.items() if s == "done"} == set(first)
    assert set(statuses.values()) <= {"done", "interrupted", "pending"}
    # a partial log and a log of another header are recorded again too
    missing = [t.run_id for t in plan.tasks if t.run_id not in first]
    mf.partial_log_path(out, missing[0]).write_bytes(b"half a log")
    if len(missing) > 1:
        mf.log_path(out, missing[1]).write_bytes(logs[next(iter(first))])
    with pytest.raises(Exception, match="--resume"):
        run_sweep(plan, out, workers=2, progress=False, echo=lambda _: None)  # without --resume: refused
    result = run_sweep(plan, out, workers=2, resume=True, progress=False, echo=lambda _: None)
    assert sorted(result.reused) == sorted(first)
    assert sorted(result.recorded) == sorted(missing)
    assert _logs(out) == logs
    assert not list(out.glob("*.partial"))
    doc = json.loads((out / "sweep.json").read_text())
    assert [t["status"] for t in doc["tasks"]] == ["done"] * 4
    assert {t["run_id"] for t in doc["tasks"] if t["reused"]} == set(first)


def test_a_task_with_a_bad_value_is_reported_and_the_rest_complete(experiment, tmp_path, neo4j_driver, neo4j_settings) -> None:
    # a value the config accepts but the babbling engine refuses when the task builds it (numbers
    # out of their documented range are refused already when the sweep is planned)
    out = tmp_path / "bad"
    plan = plan_sweep(str(experiment), SEEDS, ["babbling.mode=repeat,wild"], sim_seconds=SIM)
    lines: list[str] = []
    with pytest.raises(SweepFailed, match="2 of 4 task") as info:
        run_sweep(plan, out, workers=2, progress=False, echo=lines.append)
    assert info.value.exit_code == 1
    doc = json.loads((out / "sweep.json").read_text())
    by_value = {}
    for entry in doc["tasks"]:
        by_value.setdefault(entry["set"]["babbling.mode"], []).append(entry)
    assert [e["status"] for e in by_value["repeat"]] == ["done", "done"]
    assert [e["status"] for e in by_value["wild"]] == ["failed", "failed"]
    for entry in by_value["wild"]:
        assert entry["error"].startswith("babbling.mode = 'wild' is not a babbling mode"), entry["error"]
        assert not (out / entry["log"]).exists()
        assert f"failed {entry['run_id']}: {entry['error']}" in lines
    for entry in by_value["repeat"]:
        assert open_log(out / entry["log"]).status().ended == "completed"
    assert any(line.startswith("sweep: 4 task(s)") and "2 done, 2 failed" in line for line in lines)
    from projections.fingerprint import graph_drop

    for entry in by_value["repeat"]:
        graph_drop(neo4j_driver, neo4j_settings.database, entry["run_id"])


def test_project_then_report_dir_aggregates_the_four_runs(plan, reference, neo4j_driver, neo4j_settings) -> None:
    from mhbp.report.figures import compute
    from mhbp.report.load import read_run
    from mhbp.sweep.project import project_sweep
    from projections.fingerprint import graph_stats

    out, logs = reference
    summary = project_sweep(out, progress=False, echo=lambda _: None)
    assert summary.logs == 4 and summary.events > 0
    for task in plan.tasks:
        labels, _ = graph_stats(neo4j_driver, neo4j_settings.database, task.run_id)
        assert labels.get("State", 0) > 0
        assert (out / "tables" / "runs" / f"{task.run_id}.parquet").exists()
    again = project_sweep(out, progress=False, echo=lambda _: None)
    assert again.already == 4 and again.events == 0, "projection resumes: nothing left to apply"

    result = invoke("report", out)
    assert result.code == 0, result.output
    assert "sweep report on 4 run(s) in 2 group(s)" in result.output
    report = out / "report"
    for name in ("sweep.md", "aggregate.csv", "runs.csv", "sweep_measures.png", "sweep_curves.png"):
        assert (report / name).stat().st_size > 0
    assert (report / "sweep_curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import polars as pl

    runs = pl.read_csv(report / "runs.csv")
    assert sorted(runs["run"].to_list()) == sorted(logs)
    for row in runs.iter_rows(named=True):  # the lazy measures equal the single-run report's figures
        figures = compute(read_run(out / "tables", row["run"])).row()
        for key in ("cycles", "decide", "nothing", "rewards_count", "pain_felt", "pain_recorded", "similar_max"):
            assert row[key] == figures[key], (row["run"], key)
        assert row["rewards_sum"] == pytest.approx(figures["rewards_sum"], abs=1e-3)
    agg_table = pl.read_csv(report / "aggregate.csv")
    assert set(agg_table["decision.max_hops"].to_list()) == {3, 5}
    cycles = agg_table.filter(pl.col("measure") == "cycles").sort("decision.max_hops")
    for value, row in zip((3, 5), cycles.iter_rows(named=True)):
        mine = runs.filter(pl.col("group") == f"{plan.base.experiment} (decision.max_hops={value})")["cycles"]
        assert row["runs"] == 2 and row["mean"] == pytest.approx(mine.mean())
        assert row["ci_low"] <= row["mean"] <= row["ci_high"]
        assert row["ci_low"] >= mine.min() and row["ci_high"] <= mine.max()
    first = (report / "aggregate.csv").read_bytes()
    assert invoke("report", out).code == 0
    assert (report / "aggregate.csv").read_bytes() == first, "the bootstrap is seeded"
