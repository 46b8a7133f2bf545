"""The eleven thesis experiments as configs: they load, chain cumulatively, and flip the flags."""

from __future__ import annotations

import tomllib

import pytest

from mhbp.config.model import ALL_FUNCTIONS, RunConfig
from mhbp.config.experiments import (
    config_diff,
    list_experiments,
    load_chain,
    load_config,
    read_experiment,
)
from mhbp.config.schema import config_from_dict
from mhbp.paths import EXPERIMENTS_DIR

NAMES = ["baseline"] + [f"experiment-{n:02d}" for n in range(1, 12)]
RIGHT_ARM = {"RArmUsy", "RArmShx", "RArmEly", "RArmElx", "RArmUwy"}


def test_every_experiment_file_is_listed_and_loads() -> None:
    infos = list_experiments()
    assert [i.name for i in infos] == NAMES
    for info in infos:
        config = load_config(info.name)
        assert config.experiment == info.name
        assert config.description, f"{info.name} has no description"
        assert config.thesis_result, f"{info.name} has no thesis_result"


def test_chain_extends_the_previous_experiment() -> None:
    infos = {i.name: i for i in list_experiments()}
    assert infos["baseline"].extends is None
    for prev, name in zip(NAMES, NAMES[1:]):
        assert infos[name].extends == prev
    assert [c.experiment for _, c in load_chain("experiment-11")] == NAMES


def test_baseline_equals_the_config_defaults() -> None:
    """The defaults in mhbp/config.py are the baseline table."""
    assert config_diff(RunConfig(), load_config("baseline")) == []


def test_each_file_carries_only_its_own_changes() -> None:
    """Every key a file sets changes the value it inherits (except keys restored by revert)."""
    for (_, parent), (info, child) in zip(load_chain("experiment-11"), load_chain("experiment-11")[1:]):
        changed = {key for key, _, _ in config_diff(parent, child)}
        for section, keys in info.changes.items():
            for key in keys:
                assert f"{section}.{key}" in changed, f"{info.name} sets {section}.{key} to its inherited value"


def test_every_change_has_a_thesis_quote_comment() -> None:
    for name in NAMES[1:]:
        text = (EXPERIMENTS_DIR / f"{name}.toml").read_text()
        assert text.count('# "') + text.count('#  "') >= 1, f"{name}.toml quotes nothing from the thesis"
        assert tomllib.loads(text)["extends"]


def test_cumulative_values_along_the_chain() -> None:
    c = {n: load_config(n) for n in NAMES}
    assert "function_0006" in c["baseline"].micro_actions.enabled
    assert c["experiment-01"].micro_actions.enabled == tuple(f for f in ALL_FUNCTIONS if f != "function_0006")
    assert not c["experiment-01"].decision.explore_when_undecided
    assert c["experiment-02"].decision.explore_when_undecided
    assert c["experiment-02"].decision.cost_per_step == 0.0
    assert c["experiment-03"].decision.cost_per_step == pytest.approx(0.1)
    e4 = c["experiment-04"]
    assert e4.decision.explore_after_policy and e4.decision.max_perception_name_count == 5
    assert e4.decision.max_hops == 50 and (e4.tutor.reward, e4.tutor.penalty) == (10.0, -10.0)
    e11 = c["experiment-11"]
    # everything earlier is still there in the last one
    assert "function_0006" not in e11.micro_actions.enabled
    assert e11.decision.explore_when_undecided
    assert e11.decision.cost_per_step == pytest.approx(0.1)
    assert e11.decision.max_perception_name_count == 5
    assert (e11.tutor.reward, e11.tutor.penalty) == (10.0, -10.0)
    assert e11.graph == c["experiment-06"].graph
    assert e11.graph.sequence_rel == "SpecificSEQUENCE" and e11.graph.created_rel and e11.graph.generic_sequence
    assert e11.babbling.mode == "in_out"
    assert e11.pain.painless_reward == 0.5 == c["experiment-09"].pain.painless_reward
    assert c["experiment-08"].decision.max_hops == 50
    assert c["experiment-09"].decision.max_hops == 10 == e11.decision.max_hops
    assert e11.decision.similarity_threshold == pytest.approx(0.1)
    assert c["experiment-10"].decision.similarity_threshold == pytest.approx(0.01)
    assert not e11.babbling.own_timer and e11.brainstorm.interval_seconds == 0.0  # no timers: only when undecided
    assert e11.babbling.interval_seconds == 2.0  # when it is "time to Babble" again (figs. 43, 44)
    assert c["experiment-10"].babbling.own_timer
    assert c["experiment-10"].babbling.interval_seconds > 0 and c["experiment-10"].brainstorm.interval_seconds > 0
    assert not e11.decision.explore_after_policy
    assert e11.tutor.probability == 0.5 and c["experiment-10"].tutor.probability == 1.0
    assert e11.tutor.task == "right_hand_above_head"


def test_experiment_05_is_gone_in_06() -> None:
    e4, e5, e6 = (load_config(f"experiment-0{n}") for n in (4, 5, 6))
    e5_keys = {key for key, _, _ in config_diff(e4, e5)}
    assert e5_keys == {"perception.per_cycle", "babbling.in_weight"}
    assert e5.perception.per_cycle > e4.perception.per_cycle
    assert e5.babbling.in_weight > e4.babbling.in_weight
    assert e6.perception == e4.perception
    assert e6.babbling == e4.babbling
    # what 6 changes from 4 is only its own graph settings
    assert {key.split(".")[0] for key, _, _ in config_diff(e4, e6)} == {"graph"}
    assert read_experiment(EXPERIMENTS_DIR / "experiment-06.toml").revert == "experiment-05"


def test_bug_fix_flags_flip_at_7_and_8() -> None:
    for n, name in enumerate(NAMES):
        c = load_config(name)
        assert c.pain.recorded is (n >= 7), name
        assert c.micro_actions.f0007_keeps_position is (n >= 8), name
        assert c.micro_actions.f0007_perceives is (n >= 8), name
        assert c.decision.perceive_when_undecided is (n >= 8), name


def test_experiment_10_uses_the_right_arm_only() -> None:
    for name in ("experiment-10", "experiment-11"):
        ma = load_config(name).micro_actions
        assert set(ma.out_motors) >= RIGHT_ARM and set(ma.in_motors) >= RIGHT_ARM
        assert all(m.startswith("RArm") for m in ma.out_motors + ma.in_motors)
    assert load_config("experiment-09").micro_actions.out_motors == ()


@pytest.mark.parametrize("name", NAMES)
def test_to_dict_from_dict_round_trip(name: str) -> None:
    config = load_config(name)
    again = config_from_dict(config.to_dict())
    assert again == config
    assert isinstance(again.micro_actions.enabled, tuple)


def test_diff_lists_key_old_new() -> None:
    diff = config_diff(load_config("experiment-08"), load_config("experiment-09"))
    assert ("pain.painless_reward", 0.0, 0.5) in diff
    assert ("decision.max_hops", 50, 10) in diff
    assert len(diff) == 2


def test_experiment_10_motors_are_the_bodys_right_arm() -> None:
    """Every configured motor exists in the shipped body, and every right-arm motor is configured."""
    from mhbp.body import load_body

    body = load_body("atlas")
    right_arm = {j.name for j in body.joints if j.name.startswith("RArm")}
    assert right_arm >= RIGHT_ARM
    ma = load_config("experiment-10").micro_actions
    assert set(ma.out_motors) == right_arm == set(ma.in_motors)
