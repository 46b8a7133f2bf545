"""The ``[task]`` section: defaults change nothing (old headers, old run ids), bad values give one line."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from mhbp.config.experiments import load_config
from mhbp.config.model import RunConfig, TaskSection
from mhbp.config.schema import config_from_dict
from mhbp.errors import ConfigError
from mhbp.tasks.environment import check_task_config


def test_a_default_task_is_left_out_of_the_header_and_a_header_without_it_reads_the_default() -> None:
    base = load_config("experiment-11")
    assert base.task == TaskSection() and base.task.kind == "none"
    assert "task" not in base.to_dict(), "old run ids stay the same"
    assert config_from_dict(base.to_dict()) == base
    with_task = dataclasses.replace(base, task=TaskSection(kind="arm-over-head", probability=0.5))
    header = with_task.to_dict()
    assert header["task"]["kind"] == "arm-over-head" and header["task"]["probability"] == 0.5
    assert config_from_dict(header) == with_task


def test_a_task_table_in_an_experiment_file(tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text('extends = "experiment-11"\n[task]\nkind = "reach"\nreach_radius = 0.2\nrewards = "shuffled"\n')
    config = load_config(path)
    assert (config.task.kind, config.task.reach_radius, config.task.rewards) == ("reach", 0.2, "shuffled")
    assert config.task.episode_seconds == 20.0 and config.task.check_seconds == 1.0


@pytest.mark.parametrize(("text", "expected"), [
    ('[task]\nkindd = "reach"\n', "did you mean 'kind'"),
    ('[task]\nepisode_seconds = 0\n', "episode_seconds = 0 is out of range"),
    ('[task]\nprobability = 1.5\n', "probability = 1.5 is out of range"),
    ('[task]\nreward = "ten"\n', "reward must be a number"),
])
def test_bad_task_tables_name_file_table_and_key(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('extends = "baseline"\n' + text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert "bad.toml" in message and "[task]" in message and expected in message and "\n" not in message


@pytest.mark.parametrize(("task", "expected"), [
    (TaskSection(kind="arm-over-heda"), "task.kind = 'arm-over-heda' is not a task (did you mean 'arm-over-head'"),
    (TaskSection(kind="reach", rewards="shufled"), "task.rewards = 'shufled' is not a reward rule (did you mean 'shuffled'"),
    (TaskSection(kind="reach", episode_seconds=0.5, check_seconds=1.0), "longer than task.episode_seconds"),
])
def test_values_the_environment_cannot_run_are_one_line(task: TaskSection, expected: str) -> None:
    with pytest.raises(ConfigError) as info:
        check_task_config(dataclasses.replace(RunConfig(), task=task))
    assert expected in str(info.value) and "\n" not in str(info.value)
