"""``mhbp verify-thesis --seeds`` end to end on real MuJoCo, through the harness: two experiments
on two seeds at a short length write one sweep folder each, claims.json and claims.md, judge every
log as ``verify-thesis LOG`` does, and exit 1 when a share falls below ``--min-share``; a resumed
run records nothing new; bad input is one line and records nothing.

The seeds are this session's own (random, printed on failure): until the graph is only a sink,
every recording takes a lease on its run id in the shared Neo4j, and another engineer running
these tests at the same moment records the same run ids only if they drew the same seeds.
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path

import pytest

from mhbp.report.claims_stats import clopper_pearson
from mhbp.report.thesis_claims import verdict_of_log
from recorders.reader import open_log
from tests.harness import invoke

pytestmark = [pytest.mark.mujoco, pytest.mark.timeout(600)]

BASE_SEED = 2000 + uuid.uuid4().int % 1_000_000
SEEDS = f"{BASE_SEED}-{BASE_SEED + 1}"
ARGS = ("verify-thesis", "--seeds", SEEDS, "--only", "experiment-01", "--only", "experiment-09", "--sim-seconds", 8)


@pytest.fixture(scope="module")
def measured(tmp_path_factory, neo4j_settings) -> tuple[Path, object]:
    """Experiments 01 and 09 on two seeds × 8 simulated seconds, in this process (one worker)."""
    out = tmp_path_factory.mktemp("claims") / "out"
    return out, invoke(*ARGS, "-o", out)


def test_two_experiments_on_two_seeds_write_their_logs_and_claims(measured) -> None:
    out, result = measured
    assert result.exception is None, result.exception
    assert sorted(p.name for p in out.iterdir()) == ["claims.json", "claims.md", "experiment-01-8s", "experiment-09-8s"]
    doc = json.loads((out / "claims.json").read_text())
    assert doc["seeds"] == [BASE_SEED, BASE_SEED + 1] and doc["tutor"] == "scripted" and doc["min_share"] == 0.8
    assert "Clopper-Pearson" in doc["interval"]
    assert [(r["experiment"], r["length"], r["sim_seconds"], r["seeds"]) for r in doc["experiments"]] == [
        ("experiment-01", "given", 8.0, 2), ("experiment-09", "given", 8.0, 2)]
    for row in doc["experiments"]:
        assert [r["seed"] for r in row["runs"]] == [BASE_SEED, BASE_SEED + 1]
        for run in row["runs"]:  # each verdict is the log's own, as 'verify-thesis LOG' judges it
            log = out / run["log"]
            assert open_log(log).status().ended == "completed" and open_log(log).header.run_id == run["run_id"]
            events, verdict = verdict_of_log(log)
            assert (verdict.holds, verdict.evidence) == (run["holds"], run["evidence"])
            assert events.header.config["run"]["sim_seconds"] == 8.0 and events.header.config["tutor"]["kind"] == "scripted"
        held = sum(r["holds"] for r in row["runs"])
        assert row["held"] == held and row["interval"] == [round(v, 4) for v in clopper_pearson(held, 2)]
        assert row["failing_seeds"] == [r["seed"] for r in row["runs"] if not r["holds"]]
    manifest = json.loads((out / "experiment-09-8s" / "sweep.json").read_text())
    assert {t["status"] for t in manifest["tasks"]} == {"done"} and manifest["tutor"] == "scripted"
    md = (out / "claims.md").read_text()
    assert "| experiment-01 | 8 s (given) |" in md and "| experiment-09 | 8 s (given) |" in md


def test_the_exit_status_says_whether_every_share_reaches_min_share(measured) -> None:
    out, result = measured
    doc = json.loads((out / "claims.json").read_text())
    below = [r for r in doc["experiments"] if r["share"] < 0.8]
    assert below, "in 8 simulated seconds experiment 9 decides on no seed"  # 2 Decision cycles, no path yet
    assert result.code == 1, result.output
    assert f"below --min-share 0.8: experiment-09 at 8 s ({below[0]['held']}/2)" in result.out
    assert "[4/4] experiment-09 8 s seed" in result.out, "one line per run when not on a terminal"
    assert "holds on" in result.out


def test_a_resumed_run_records_nothing_new(measured) -> None:
    out, _ = measured
    logs = sorted(out.glob("*/*.mcap"))
    stamps = {p: p.stat().st_mtime_ns for p in logs}
    claims = (out / "claims.json").read_bytes()
    line = invoke(*ARGS, "-o", out).one_error_line()
    assert f"-o {out} is not empty" in line and "--resume" in line
    result = invoke(*ARGS, "-o", out, "--resume", "--min-share", 0)
    assert result.code == 0, result.output
    assert "(0 recorded, 4 kept from an earlier run)" in result.out
    assert result.out.count("kept (complete log from an earlier run)") == 4
    assert sorted(out.glob("*/*.mcap")) == logs and {p: p.stat().st_mtime_ns for p in logs} == stamps, "no log was rewritten"
    again = json.loads((out / "claims.json").read_bytes())
    assert [r["runs"] for r in again["experiments"]] == [r["runs"] for r in json.loads(claims)["experiments"]]
    assert again["min_share"] == 0 and not any(r["below_min_share"] for r in again["experiments"])


def test_resuming_with_other_seeds_is_refused_before_anything_runs(measured) -> None:
    out, _ = measured
    before = sorted(p.name for p in out.glob("*/*"))
    line = invoke("verify-thesis", "--seeds", f"{BASE_SEED}-{BASE_SEED + 2}", "--only", "experiment-01",
                  "--sim-seconds", 8, "-o", out, "--resume").one_error_line()
    assert "experiment-01-8s holds a sweep of other runs" in line and "give the same --seeds" in line
    assert sorted(p.name for p in out.glob("*/*")) == before


@pytest.mark.parametrize("args,words", [
    (["--seeds", "0-1", "--only", "experimnt-09"], "--only 'experimnt-09' is not an experiment (did you mean 'experiment-09'?)"),
    (["--seeds", "0-1", "--only", "experiment-11", "--length", "thesiss"], "--length 'thesiss' is not a length (did you mean 'thesis'?)"),
    (["--seeds", "5-2"], "the range 5-2 runs backwards"),
    (["--seeds", "a"], "'a' is not a seed or a range"),
    (["--seeds", "0-1", "--sim-seconds", "-3"], "--sim-seconds -3.0 must be a positive number"),
    (["--seeds", "0-1", "--sim-seconds", "60", "--length", "both"], "contradict each other"),
    (["--seeds", "0-1", "--min-share", "1.5"], "--min-share 1.5 must be a share between 0 and 1"),
    (["--seeds", "0-1", "--workers", "0"], "--workers 0 must be a whole number >= 1"),
])
@pytest.mark.timeout(120)  # no recording: the module's longer timeout is for the measured runs
def test_bad_input_is_one_line_and_records_nothing(tmp_path: Path, args: list[str], words: str) -> None:
    out = tmp_path / "out"
    line = invoke("verify-thesis", *args, "-o", out).one_error_line()
    assert words in line, line
    assert not out.exists()


@pytest.mark.timeout(120)
def test_options_of_a_seeds_run_need_seeds_and_seeds_take_no_logs(tmp_path: Path) -> None:
    line = invoke("verify-thesis", "--only", "experiment-01").one_error_line()
    assert "--only applies only with --seeds" in line
    line = invoke("verify-thesis", "--seeds", "0-1", tmp_path / "a.mcap", "-o", tmp_path / "o").one_error_line()
    assert "takes no LOGS" in line
    line = invoke("verify-thesis", "--seeds", "0-1").one_error_line()
    assert "--seeds needs -o DIR" in line
    (tmp_path / "file").write_text("x")
    line = invoke("verify-thesis", "--seeds", "0-1", "--only", "experiment-01", "-o", tmp_path / "file").one_error_line()
    assert "is a file, not a folder" in line and (tmp_path / "file").read_text() == "x"


@pytest.mark.slow
def test_ctrl_c_keeps_the_finished_logs_writes_no_claims_and_resume_finishes(tmp_path: Path, neo4j_env) -> None:
    from tests.harness import spawn

    out = tmp_path / "stopped"
    seeds = f"{BASE_SEED + 10}-{BASE_SEED + 13}"
    args = ("verify-thesis", "--seeds", seeds, "--only", "experiment-01", "--sim-seconds", 30, "-o", out, "--min-share", 0)
    with spawn(*args, env=neo4j_env) as child:
        child.wait_for(lambda: any(out.glob("*/*.mcap")), "finished run", timeout=600)
        child.interrupt()
        result = child.finish()
    assert result.code == 130, result.err
    last = result.err_lines[-1]
    assert last.startswith("error: verify-thesis interrupted at experiment-01 30 s") and f"--resume -o {out}" in last, last
    assert not (out / "claims.json").exists() and not (out / "claims.md").exists(), "no claims from part of the runs"
    kept = sorted(out.glob("*/*.mcap"))
    assert 1 <= len(kept) < 4 and all(open_log(p).status().ended == "completed" for p in kept)
    resumed = invoke(*args, "--resume")
    assert resumed.code == 0, resumed.output
    assert f"({4 - len(kept)} recorded, {len(kept)} kept from an earlier run)" in resumed.out
    assert json.loads((out / "claims.json").read_text())["experiments"][0]["seeds"] == 4
