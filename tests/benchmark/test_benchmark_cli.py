"""``mhbp benchmark learning``: its help, and the one-line refusals that stop it before anything runs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.harness import invoke


def _flat(text: str) -> str:
    return " ".join(re.sub(r"[│╭╮╰╯─]", " ", text).split())


def test_help_says_what_it_does_and_names_every_option() -> None:
    result = invoke("benchmark", "learning", "--help")
    assert result.code == 0, result.output
    out = _flat(result.output)
    assert "Compare learning agents on an episodic task" in out
    for option in ("--task", "--agents", "--seeds", "--minutes", "--tier", "--output", "--workers", "--resume", "--force"):
        assert option in out
    assert "'smoke' = seeds 0-2 × 3 minutes" in out
    assert "summary.json" in out and "curves.png" in out
    group = _flat(invoke("benchmark", "--help").output)
    assert "learning" in group and "bootstrap confidence intervals" in group


@pytest.mark.mujoco  # planning imports the body's module (MuJoCo), whether or not it gets that far
@pytest.mark.parametrize(
    "args,words",
    [
        (["--agents", "oracel"], "unknown agent 'oracel' (did you mean 'oracle'?)"),
        (["--agents", "oracle,oracle"], "'oracle' is listed twice"),
        (["--agents", ","], "names no agent"),
        (["--task", "arm-over-haed", "--agents", "oracle"], "arm-over-haed"),
        (["--agents", "oracle", "--seeds", "5-2"], "the range 5-2 runs backwards"),
        (["--agents", "oracle", "--seeds", "a"], "'a' is not a seed or a range"),
        (["--agents", "oracle", "--minutes", "0.1"], "shorter than one episode"),
        (["--agents", "oracle", "--minutes", "-3"], "must be a positive number"),
        (["--agents", "oracle", "--minutes", "2000"], "at most 1440 simulated minutes"),
        (["--agents", "oracle", "--tier", "smok"], "'smok' is not a tier (did you mean 'smoke'?)"),
    ],
)
def test_bad_arguments_are_one_line_and_write_nothing(tmp_path: Path, args: list[str], words: str) -> None:
    out = tmp_path / "bench"
    result = invoke("benchmark", "learning", *args, "-o", out)
    line = result.one_error_line()
    assert words in line, line
    assert not out.exists()


@pytest.mark.mujoco
def test_unknown_task_suggests_the_closest(tmp_path: Path) -> None:
    line = invoke("benchmark", "learning", "--task", "arm-over-haed", "--agents", "oracle", "-o", tmp_path / "b").one_error_line()
    assert "did you mean 'arm-over-head'" in line, line


@pytest.mark.mujoco
def test_a_folder_that_is_not_empty_needs_resume_or_force(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    out.mkdir()
    (out / "notes.txt").write_text("mine\n")
    line = invoke("benchmark", "learning", "--agents", "oracle", "--tier", "smoke", "-o", out).one_error_line()
    assert f"-o {out} is not empty (1 entries: notes.txt)" in line and "--resume" in line and "--force" in line
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    line = invoke("benchmark", "learning", "--agents", "oracle", "--resume", "--force", "-o", out).one_error_line()
    assert "--resume and --force contradict each other" in line
    (tmp_path / "file").write_text("x")
    line = invoke("benchmark", "learning", "--agents", "oracle", "-o", tmp_path / "file").one_error_line()
    assert "is a file, not a folder" in line


@pytest.mark.mujoco
def test_force_never_clears_a_folder_of_another_sweep(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.json").write_text('{"format": "mhbp-sweep/1", "target": "experiment-11", "tasks": [{"run_id": "r1"}]}\n')
    (out / "r1.mcap").write_bytes(b"a log")
    line = invoke("benchmark", "learning", "--agents", "oracle", "--force", "-o", out).one_error_line()
    assert "holds a sweep (experiment-11), not a learning benchmark" in line
    assert (out / "r1.mcap").read_bytes() == b"a log" and (out / "sweep.json").is_file()
