"""Sweep planning without Ray: seeds, ``--set`` options and task expansion (pure logic)."""

from __future__ import annotations

import pytest

from mhbp.config import overrides
from mhbp.errors import ConfigError
from mhbp.sweep.tasks import parse_seeds, plan_sweep
from tests.harness import run


def test_seeds_ranges_and_lists() -> None:
    assert parse_seeds("0-3") == [0, 1, 2, 3]
    assert parse_seeds("7") == [7]
    assert parse_seeds("0,3,5-7") == [0, 3, 5, 6, 7]


@pytest.mark.parametrize("text,words", [("3-1", "backwards"), ("a", "not a seed"), ("0,0-2", "twice"), ("-1", "not a seed")])
def test_bad_seeds_are_one_line(text: str, words: str) -> None:
    with pytest.raises(ConfigError, match=words):
        parse_seeds(text)


def test_set_values_are_typed_like_the_toml_files() -> None:
    assert overrides.parse_set("decision.max_hops=2,4") == ("decision.max_hops", [2, 4])
    assert overrides.parse_set("decision.similarity_threshold=1,0.25") == ("decision.similarity_threshold", [1.0, 0.25])
    assert overrides.parse_set("babbling.mode=out,baseline") == ("babbling.mode", ["out", "baseline"])
    assert overrides.parse_set("pain.recorded=true,false") == ("pain.recorded", [True, False])
    key, values = overrides.parse_set('micro_actions.out_motors=["RArmShx"],["RArmShx", "RArmElx"]')
    assert values == [("RArmShx",), ("RArmShx", "RArmElx")]


@pytest.mark.parametrize(
    "option,words",
    [
        ("decision.max_hop=1", "did you mean 'max_hops'"),
        ("decison.max_hops=1", "did you mean 'decision'"),
        ("decision.max_hops=two", "must be an integer"),
        ("decision.max_hops", "not KEY=VALUE"),
        ("decision.max_hops=1,1", "given twice"),
        ("decision.max_hops=1,", "empty value"),
        ("max_hops=1", "section.key"),
    ],
)
def test_bad_set_options_name_the_key(option: str, words: str) -> None:
    with pytest.raises(ConfigError, match=words) as info:
        overrides.parse_set(option)
    assert "\n" not in str(info.value)


def test_plan_is_seeds_times_the_product_of_the_values() -> None:
    plan = plan_sweep("experiment-02", [0, 1, 2], ["decision.max_hops=2,4", "pain.recorded=true,false"], sim_seconds=5)
    assert len(plan.tasks) == 12
    assert len({t.run_id for t in plan.tasks}) == 12
    assert [t.index for t in plan.tasks] == list(range(12))
    first = plan.tasks[0]
    assert first.seed == 0 and first.sets == (("decision.max_hops", 2), ("pain.recorded", True))
    assert first.config.decision.max_hops == 2 and first.config.pain.recorded is True
    assert first.config.run.sim_seconds == 5.0
    assert plan.tasks[-1].seed == 2 and plan.tasks[-1].sets == (("decision.max_hops", 4), ("pain.recorded", False))
    assert all(t.run_id.startswith(f"experiment-02-s{t.seed}-") for t in plan.tasks)


def test_a_human_tutor_is_refused() -> None:
    with pytest.raises(ConfigError, match="human tutor"):
        plan_sweep("baseline", [0], ["tutor.kind=scripted,human"])
    with pytest.raises(ConfigError, match="human tutor"):
        plan_sweep("baseline", [0], tutor="human")


def test_the_cli_refuses_a_bad_key_before_anything_starts(tmp_path) -> None:
    out = tmp_path / "sweep"
    proc = run("sweep", "baseline", "--seeds", "0-1", "--set", "decision.max_hop=1,2", "-o", out)
    assert proc.code == 2
    lines = proc.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: --set decision.max_hop:") and "did you mean 'max_hops'" in lines[0]
    assert not out.exists()


def test_record_takes_one_value_per_key() -> None:
    with pytest.raises(ConfigError, match="must be an integer"):
        overrides.parse_sets(["decision.max_hops=2,4"], many=False)
    assert overrides.parse_sets(['micro_actions.out_motors=["RArmShx", "RArmElx"]'], many=False) == [
        ("micro_actions.out_motors", [("RArmShx", "RArmElx")])
    ]


def test_a_seed_too_large_for_the_run_header_is_refused_up_front(tmp_path) -> None:
    """A run header holds 64-bit signed integers: a larger seed is refused before any task starts
    (it used to be accepted and to fail in every task)."""
    with pytest.raises(ConfigError, match=r"seed 100000000000000000000000 is too large.*2\*\*63 - 1"):
        plan_sweep("baseline", [10**23])
    assert plan_sweep("baseline", [2**63 - 1], sim_seconds=1).tasks[0].seed == 2**63 - 1
    out = tmp_path / "sweep"
    proc = run("sweep", "baseline", "--seeds", f"0,{10**23}", "--sim-seconds", "1", "-o", out)
    assert "is too large" in proc.one_error_line() and proc.code == 2
    assert not out.exists()


def test_the_output_folder_s_parent_must_exist_as_for_record(tmp_path) -> None:
    """One rule for every -o (mhbp.outputs): the folder a sweep writes is created, its parent never is."""
    out = tmp_path / "no" / "such" / "sweep"
    proc = run("sweep", "baseline", "--seeds", "0", "--sim-seconds", "1", "--graph", "none", "-o", out)
    line = proc.one_error_line()
    assert f"-o folder {out.parent} does not exist" in line, line
    assert list(tmp_path.iterdir()) == []
    recorded = run("record", "baseline", "--sim-seconds", "1", "--graph", "none", "-q", "-o", out.parent / "x.mcap")
    assert f"output folder {out.parent} does not exist" in recorded.one_error_line()
    assert list(tmp_path.iterdir()) == []


def test_workers_beyond_the_cpu_count_are_capped_with_a_note(tmp_path) -> None:
    """Capped before anything starts: a sweep whose every task is already done needs no Ray at all."""
    from mhbp.sweep.run import local_cpus, run_sweep

    plan = plan_sweep("baseline", [0], sim_seconds=1)
    first = run_sweep(plan, tmp_path / "s", workers=1, in_process=True, graph="none", progress=False, echo=lambda _: None)
    assert first.recorded == [plan.tasks[0].run_id]
    lines: list[str] = []
    again = run_sweep(plan, tmp_path / "s", workers=1000, resume=True, graph="none", progress=False, echo=lines.append)
    assert again.reused == [plan.tasks[0].run_id]
    assert lines[0] == f"note: --workers 1000 is more than the {local_cpus()} CPU(s) of this machine; using {local_cpus()}"
    assert again.manifest["workers"] == local_cpus()
