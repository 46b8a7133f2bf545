"""Every numeric setting has a documented range, checked when a config is read: the configs that
validated but then crashed or never ended are refused in one line naming file, key, value, range."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from mhbp.config import schema
from mhbp.config.experiments import load_config
from mhbp.config.schema import config_from_dict
from mhbp.config.fields import Range, dataclass_types, field_ranges
from mhbp.config.model import RunConfig
from mhbp.registry import ENGINES, config_class
from mhbp.errors import ConfigError
from mhbp.run.options import override


def _numeric_fields() -> list[tuple[type, str]]:
    """Every numeric setting: the core sections' and the built-in engines' own tables'."""
    classes = list(schema.section_types().values())
    classes += [c for c in (config_class(ENGINES.get(name)) for name in ENGINES.names()) if c is not None]
    return [(cls, key) for cls in classes for key, tp in dataclass_types(cls).items() if tp in (int, float)]


def test_every_numeric_field_has_a_range_that_holds_its_default() -> None:
    fields = _numeric_fields()
    assert len(fields) > 30
    assert any(cls.__name__ == "CuriosityConfig" for cls, _ in fields), "engine tables are walked too"
    for cls, key in fields:
        allowed = field_ranges(cls).get(key)
        assert isinstance(allowed, Range), f"{cls.__name__}.{key} has no documented range"
        default = next(f.default for f in dataclasses.fields(cls) if f.name == key)
        assert default in allowed, (cls.__name__, key)


def test_every_shipped_experiment_is_in_range() -> None:
    for path in sorted(Path("experiments").glob("*.toml")):
        assert load_config(path).experiment == path.stem


@pytest.mark.parametrize(
    ("table", "key", "value", "shown"),
    [
        ("run", "timestep", "1e-12", "[0.0001, 0.01]"),
        ("babbling", "max_repeat", "1000000000", "[1, 100]"),
        ("decision", "max_hops", "1000000", "[1, 100]"),
        ("babbling", "interval_seconds", "-1", "[0, 86400]"),
        ("run", "micro_action_seconds", "0", "[0.01, 60]"),
        ("run", "sim_seconds", "0", "(0, 86400]"),
        ("tutor", "probability", "1.5", "[0, 1]"),
    ],
)
def test_a_value_out_of_range_is_one_line_naming_file_key_value_and_range(
    tmp_path: Path, table: str, key: str, value: str, shown: str
) -> None:
    path = tmp_path / "edge.toml"
    path.write_text(f'extends = "baseline"\n[{table}]\n{key} = {value}\n')
    with pytest.raises(ConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert "\n" not in message
    assert "edge.toml" in message and f"[{table}] {key} = " in message and shown in message and "out of range" in message


def test_a_run_header_out_of_range_is_refused_too() -> None:
    data = RunConfig().to_dict()
    data["decision"]["max_hops"] = 1_000_000
    with pytest.raises(ConfigError, match=r"run header: \[decision\] max_hops = 1000000 is out of range"):
        config_from_dict(data)


def test_sim_seconds_on_the_command_line_is_bounded() -> None:
    with pytest.raises(ConfigError, match=r"--sim-seconds 1000000000.0 must be a number of simulated seconds in \(0, 86400\]"):
        override(RunConfig(), sim_seconds=1e9)


def test_toml_nested_5000_deep_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "deep.toml"
    path.write_text('extends = "baseline"\n[run]\nsim_seconds = ' + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError, match="deep.toml: not valid TOML: arrays or tables nested too deeply"):
        load_config(path)
    path.write_text("x = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n")
    with pytest.raises(ConfigError, match="nested too deeply"):
        load_config(path)


def test_the_edges_of_the_ranges_run_and_end(tmp_path: Path, cleanup: list[str]) -> None:
    """A short recording at the slow ends of the ranges finishes (real MuJoCo, the real graph)."""
    from mhbp.run.record import record

    path = tmp_path / "edges.toml"
    path.write_text(
        'extends = "baseline"\n[run]\nsim_seconds = 1.0\ntimestep = 0.0001\nmicro_action_seconds = 0.01\n'
        "[babbling]\ninterval_seconds = 0.0\nmin_repeat = 100\nmax_repeat = 100\n"
        "[decision]\nmax_hops = 100\ninterval_seconds = 0.1\n[brainstorm]\nmax_size = 100\ninterval_seconds = 0.2\n"
    )
    config = load_config(path)
    result = record(config, 0, out=tmp_path / "edges.mcap", run_id="i16-config-edges", handle_sigint=False)
    cleanup.append(result.header.run_id)
    assert result.completed and result.stats.sim_ns >= 1_000_000_000


def test_an_engine_table_value_out_of_range_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "curious.toml"
    path.write_text('extends = "baseline"\n[engines]\nextra = ["curiosity"]\n[engines.curiosity]\nreward = 1e9\n')
    with pytest.raises(ConfigError, match=r"curious.toml: \[engines.curiosity\] reward = 1000000000.0 is out of range: it must be in \[-1000, 1000\]"):
        load_config(path)
