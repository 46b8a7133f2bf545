"""The benchmark's agents as config presets (pure config: no body, no log)."""

from __future__ import annotations

import pytest

from mhbp.benchmark.agents import AGENTS, ENGINE_AGENTS, TASKS, benchmark_config
from mhbp.config.engine_tables import complete
from mhbp.config.experiments import load_config
from mhbp.config.schema import config_from_dict
from mhbp.registry import ENGINES
from mhbp.errors import ConfigError
from mhbp.tasks.poses import RIGHT_ARM

SPEC = ("oracle", "random-walk", "random", "thesis", "control", "shuffled", "qtable", "mfec", "graph", "qtable-tuned",
        "mfec-tuned", "ppo", "dqn")


def test_every_agent_of_the_spec_has_a_preset_on_the_common_base() -> None:
    assert set(AGENTS) == set(SPEC) and all(AGENTS[n].name == n and AGENTS[n].summary for n in SPEC)
    for name in SPEC:
        config = benchmark_config("arm-over-head", name, 2.5)
        ma = config.micro_actions
        assert ma.out_motors == RIGHT_ARM and ma.in_motors == RIGHT_ARM
        assert ma.f0007_keeps_position and ma.f0007_perceives
        assert config.tutor.kind == "none" and config.run.sim_seconds == 150.0 + config.run.timestep and config.run.joint_state_hz == 1.0
        assert config.task.kind == "arm-over-head" and not config.pain.recorded and config.pain.painless_reward == 0
        assert config.experiment == f"arm-over-head-{name}"


@pytest.mark.parametrize("name", ENGINE_AGENTS)
def test_engine_agents_run_alone_every_half_second(name: str) -> None:
    config = benchmark_config("reach", name, 1)
    assert config.engines.extra == (name.removesuffix("-tuned"),) and config.engines.interval_seconds == 0.5
    assert not (config.babbling.enabled or config.brainstorm.enabled or config.decision.enabled)


def test_the_thesis_agents() -> None:
    exp11 = load_config("experiment-11")
    thesis = benchmark_config("arm-over-head", "thesis", 1)
    assert (thesis.babbling, thesis.brainstorm) == (exp11.babbling, exp11.brainstorm)
    assert thesis.decision == exp11.decision and thesis.engines.extra == ()
    control = benchmark_config("arm-over-head", "control", 1)
    assert control.decision.similarity_threshold == 0.0
    assert control.decision == exp11.decision.__class__(**{**exp11.decision.__dict__, "similarity_threshold": 0.0})
    assert benchmark_config("arm-over-head", "shuffled", 1).task.rewards == "shuffled"
    random = benchmark_config("arm-over-head", "random", 1)
    assert random.babbling.enabled and random.babbling.interval_seconds > 0 and random.babbling.own_timer  # its own timer
    assert not random.brainstorm.enabled and not random.decision.enabled


def test_the_distractor_adds_pain_painless_rewards_and_a_tutor_half_the_time() -> None:
    config = benchmark_config("arm-over-head-distractor", "thesis", 1)
    assert config.task.kind == "arm-over-head-distractor" and config.task.probability == 0.5
    assert config.pain.recorded and config.pain.penalty == -0.5 and config.pain.painless_reward == 0.5
    assert set(TASKS) == {"arm-over-head", "arm-over-head-distractor", "reach"}


def test_the_registered_agents_make_a_header_that_reads_back() -> None:
    for name in SPEC:
        if name in ENGINE_AGENTS and name not in ENGINES:
            continue  # written by others: the preset names the engine, the header needs its class
        config = complete(benchmark_config("arm-over-head", name, 1))
        assert config_from_dict(config.to_dict()) == config, name


@pytest.mark.parametrize(("task", "agent", "expected"), [
    ("arm-over-head", "orcale", "unknown agent 'orcale' (did you mean 'oracle'"),
    ("reech", "oracle", "unknown task 'reech' (did you mean 'reach'"),
    ("reach", "oracle", "minutes = 0"),
])
def test_unknown_names_and_bad_minutes_are_one_line(task: str, agent: str, expected: str) -> None:
    with pytest.raises(ConfigError) as info:
        benchmark_config(task, agent, 0 if expected.startswith("minutes") else 1)
    assert expected in str(info.value) and "\n" not in str(info.value)
