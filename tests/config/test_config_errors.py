"""Bad experiment files and bad run headers give one clear ConfigError naming file, table and key."""

from __future__ import annotations

from pathlib import Path

import pytest

from mhbp.errors import ConfigError
from mhbp.config.experiments import load_config
from mhbp.config.schema import config_from_dict


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def error_of(target: object) -> str:
    with pytest.raises(ConfigError) as info:
        load_config(target)  # type: ignore[arg-type]
    return str(info.value)


def test_unknown_key_names_file_table_key_and_suggests(tmp_path: Path) -> None:
    path = write(tmp_path, "mine", 'extends = "experiment-03"\n[decision]\ncost_per_stp = 0.2\n')
    msg = error_of(path)
    assert "mine.toml" in msg and "[decision]" in msg and "'cost_per_stp'" in msg
    assert "did you mean 'cost_per_step'" in msg


def test_unknown_table_and_top_level_key(tmp_path: Path) -> None:
    msg = error_of(write(tmp_path, "t1", "[decisoin]\nmax_hops = 3\n"))
    assert "t1.toml" in msg and "'decisoin'" in msg and "did you mean 'decision'" in msg
    msg = error_of(write(tmp_path, "t2", 'extend = "baseline"\n'))
    assert "'extend'" in msg and "did you mean 'extends'" in msg


def test_wrong_type_names_key_expected_type_and_value(tmp_path: Path) -> None:
    msg = error_of(write(tmp_path, "typed", '[decision]\nmax_hops = "50"\n'))
    assert "typed.toml" in msg and "max_hops" in msg and "an integer" in msg and "'50'" in msg
    msg = error_of(write(tmp_path, "typed2", "[pain]\nrecorded = 1\n"))
    assert "recorded" in msg and "boolean" in msg and "1" in msg
    msg = error_of(write(tmp_path, "typed3", '[micro_actions]\nenabled = ["function_0001", 2]\n'))
    assert "enabled" in msg and "array of strings" in msg
    msg = error_of(write(tmp_path, "typed4", "decision = 3\n"))
    assert "'decision' must be a table" in msg


def test_int_is_accepted_for_a_float_field(tmp_path: Path) -> None:
    config = load_config(write(tmp_path, "ints", 'extends = "baseline"\n[pain]\npainless_reward = 1\n'))
    assert config.pain.painless_reward == 1.0 and isinstance(config.pain.painless_reward, float)


def test_cycle_names_the_files(tmp_path: Path) -> None:
    write(tmp_path, "a", 'extends = "b"\n')
    write(tmp_path, "b", 'extends = "c"\n')
    write(tmp_path, "c", 'extends = "a"\n')
    msg = error_of(tmp_path / "a.toml")
    assert "cycle" in msg
    assert "a.toml -> " in msg and "b.toml" in msg and "c.toml" in msg and msg.count("a.toml") == 2


def test_self_extension_is_a_cycle(tmp_path: Path) -> None:
    msg = error_of(write(tmp_path, "me", 'extends = "me"\n'))
    assert "cycle" in msg and "me.toml" in msg


def test_malformed_toml_gives_file_and_line(tmp_path: Path) -> None:
    path = write(tmp_path, "broken", 'extends = "baseline"\n\n[decision\nmax_hops = 3\n')
    msg = error_of(path)
    assert "broken.toml:3:" in msg and "not valid TOML" in msg


def test_unknown_experiment_name_suggests(tmp_path: Path) -> None:
    msg = error_of("experiment-8")
    assert "unknown experiment 'experiment-8'" in msg and "did you mean 'experiment-08'" in msg
    msg = error_of(write(tmp_path, "child", 'extends = "experiment-O8"\n'))
    assert "child.toml" in msg and "extends = 'experiment-O8'" in msg and "did you mean 'experiment-08'" in msg


def test_missing_file(tmp_path: Path) -> None:
    msg = error_of(tmp_path / "nope.toml")
    assert "nope.toml" in msg and "does not exist" in msg


def test_revert_must_name_an_ancestor(tmp_path: Path) -> None:
    msg = error_of(write(tmp_path, "r", 'extends = "experiment-03"\nrevert = "experiment-05"\n'))
    assert "r.toml" in msg and "not an ancestor" in msg


def test_user_file_extends_a_shipped_experiment(tmp_path: Path) -> None:
    config = load_config(write(tmp_path, "longer", 'extends = "experiment-08"\n[run]\nsim_seconds = 300\n'))
    assert config.experiment == "longer"
    assert config.run.sim_seconds == 300.0
    assert config.micro_actions.f0007_keeps_position and config.decision.max_hops == 50
    assert config.thesis_result == ""  # not inherited


def test_from_dict_is_strict() -> None:
    good = load_config("experiment-04").to_dict()
    bad = dict(good, decision=dict(good["decision"], max_hopz=3))
    with pytest.raises(ConfigError, match=r"run header: \[decision\] has unknown key 'max_hopz'.*did you mean 'max_hops'"):
        config_from_dict(bad)
    bad = dict(good, tutor=dict(good["tutor"], reward="ten"))
    with pytest.raises(ConfigError, match=r"\[tutor\] reward must be a number, got 'ten'"):
        config_from_dict(bad)
    with pytest.raises(ConfigError, match="unknown config key 'grpah'"):
        config_from_dict(dict(good, grpah={}))


def test_from_dict_fills_missing_keys_with_defaults() -> None:
    """An older header without a newer field still loads (the field takes its default)."""
    data = load_config("experiment-09").to_dict()
    del data["thesis_result"]
    del data["babbling"]["in_weight"]
    config = config_from_dict(data)
    assert config.babbling.in_weight == 1.0 and config.pain.painless_reward == 0.5
