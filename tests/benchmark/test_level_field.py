"""The level field: every agent's preset on every task perceives the six right-arm joints (and
whatever the task perceives) and acts through the same micro-actions; no preset outside the
``*-tuned`` agents picks joints or bins for a task (pure config: no body, no log)."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.benchmark.agents import AGENTS, TASKS, TUNED_SUFFIX, benchmark_config
from mhbp.config.model import RunConfig
from mhbp.tasks.poses import RIGHT_ARM

LEVEL = tuple(name for name in AGENTS if not name.endswith(TUNED_SUFFIX))
TUNED = tuple(name for name in AGENTS if name.endswith(TUNED_SUFFIX))


def level_field_problems(config: RunConfig) -> list[str]:
    """What in ``config`` departs from the level field (an empty list: nothing)."""
    problems = []
    ma = config.micro_actions
    for field in ("out_motors", "in_motors"):
        if tuple(getattr(ma, field)) != RIGHT_ARM:
            problems.append(f"micro_actions.{field} = {getattr(ma, field)}")
    for name, settings in config.engines.tables:
        values = dataclasses.asdict(settings) if dataclasses.is_dataclass(settings) else dict(settings)
        joints = values.get("joints")
        if joints is not None and tuple(joints) != RIGHT_ARM:
            problems.append(f"[engines.{name}] joints = {list(joints)} (a subset of the arm)")
        bins = values.get("bins")
        if bins is not None and len(set(bins)) != 1:
            problems.append(f"[engines.{name}] bins = {list(bins)} (not the same for every joint)")
        channels = values.get("channels")
        if channels and tuple(channels) != RIGHT_ARM:
            problems.append(f"[engines.{name}] channels = {list(channels)} (a subset of the arm)")
        if values.get("context_channels"):
            problems.append(f"[engines.{name}] context_channels = {list(values['context_channels'])} (not all the task perceives)")
    return problems


@pytest.mark.parametrize("task", sorted(TASKS))
@pytest.mark.parametrize("agent", LEVEL)
def test_every_preset_outside_the_tuned_agents_is_on_the_level_field(task: str, agent: str) -> None:
    assert level_field_problems(benchmark_config(task, agent, 1)) == []


@pytest.mark.parametrize("agent", LEVEL)
def test_no_preset_changes_with_the_task(agent: str) -> None:
    """The same perception, actions and engine settings on every task (only [task] and [pain] differ)."""
    configs = [benchmark_config(task, agent, 1) for task in sorted(TASKS)]
    for config in configs[1:]:
        assert config.micro_actions == configs[0].micro_actions
        assert config.engines == configs[0].engines
        for section in ("babbling", "brainstorm", "decision"):
            assert getattr(config, section) == getattr(configs[0], section)


def test_the_tuned_agents_are_the_ones_off_the_level_field() -> None:
    """The check can fail: the hand-tuned variants pick the shoulder and elbow joints (and qtable-tuned its bins)."""
    assert set(TUNED) == {"qtable-tuned", "mfec-tuned"}
    for agent in TUNED:
        problems = level_field_problems(benchmark_config("arm-over-head", agent, 1))
        assert any("joints = ['RArmUsy', 'RArmShx', 'RArmEly', 'RArmElx']" in p for p in problems), problems
    assert any("bins = [1, 6, 1, 4]" in p for p in level_field_problems(benchmark_config("reach", "qtable-tuned", 1)))
