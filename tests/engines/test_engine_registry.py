"""Engines found Gymnasium-style (by name, entry point or ``"module:Class"``), each validating its
own ``[engines.<name>]`` table; a third-party engine recorded and replayed purely through config."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import pytest

from mhbp.cli.experiments import render_config
from mhbp.config.engine_tables import upgrade_header_config
from mhbp.config.experiments import load_config
from mhbp.config.schema import config_from_dict
from mhbp.engines.curiosity import CuriosityConfig, CuriosityEngine
from mhbp.registry import ENGINE_GROUP as GROUP, ENGINES
from mhbp.errors import ConfigError, RegistryError
from mhbp.replay.run import replay
from mhbp.paths import LOGS_DIR
from mhbp.replay.shipped import SHIPPED
from mhbp.run.header import derived_run_id
from mhbp.run.record import record, resolve_config
from recorders.events import MacroActionCreated, MicroActionExecuted
from recorders.reader import open_log, read_events
from tests.engines.plugin_pkg.eng import MyConfig, MyEngine

SPEC = "tests.engines.plugin_pkg.eng:MyEngine"


def _toml(tmp_path: Path, body: str, name: str = "plugin-run") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text('extends = "baseline"\n' + body, encoding="utf-8")
    return path


# ---------------------------------------------------------------------- finding an engine


def test_builtins_are_registered_by_name_and_a_class_by_its_module() -> None:
    assert {"babbling", "brainstorm", "understanding", "decision", "curiosity"} <= set(ENGINES.names())
    assert ENGINES.get("curiosity") is CuriosityEngine
    assert ENGINES.get(SPEC) is MyEngine


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("curiosty", "unknown engine 'curiosty' (did you mean 'curiosity'?)"),
        ("tests.engines.plugin_pkg.eng:MyEngin", "has no 'MyEngin' (did you mean 'MyEngine'?)"),
        ("tests.engines.plugin_pkg.nowhere:MyEngine", "cannot import module 'tests.engines.plugin_pkg.nowhere'"),
        ("tests.engines.plugin_pkg.eng:NotAnEngine", "not an engine class"),
        ("tests.engines.plugin_pkg.eng:MyConfig", "not an engine class"),
        ("os:system", "standard-library module"),
        ("tests.engines/plugin:Engine", "is not of the form 'package.module:Class'"),
        ("", "non-empty string"),
    ],
)
def test_a_name_that_finds_no_engine_says_why(spec: str, message: str) -> None:
    with pytest.raises(RegistryError) as caught:
        ENGINES.get(spec)
    assert message in str(caught.value) and "\n" not in str(caught.value)


def test_an_entry_point_of_an_installed_distribution_is_found(tmp_path, monkeypatch) -> None:
    info = tmp_path / "mhbp_test_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: mhbp-test-plugin\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[{GROUP}]\nep-engine = {SPEC}\n", encoding="utf-8")
    with pytest.raises(RegistryError, match="unknown engine 'ep-engine'"):
        ENGINES.get("ep-engine")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert "ep-engine" in {p.name for p in importlib.metadata.entry_points(group=GROUP)}
    assert ENGINES.get("ep-engine") is MyEngine
    with pytest.raises(RegistryError, match="did you mean 'ep-engine'"):
        ENGINES.get("ep-engin")
    config = load_config(_toml(tmp_path, '[engines]\nextra = ["ep-engine"]\n\n[engines.my-engine]\nevery = 3\n'))
    assert config.engines.settings("my-engine") == MyConfig(every=3)


# ---------------------------------------------------------------------- each engine's own table


def test_an_engine_table_is_validated_by_the_engines_own_schema(tmp_path) -> None:
    config = load_config(_toml(tmp_path, f'[engines]\nextra = ["{SPEC}"]\n\n[engines.my-engine]\ngreeting = "hi"\n'))
    assert config.engines.settings("my-engine") == MyConfig(greeting="hi", every=1), "defaults filled in"
    assert config.to_dict()["engines"]["my-engine"] == {"greeting": "hi", "every": 1}
    assert config_from_dict(config.to_dict()) == config
    assert '[engines.my-engine]\ngreeting = "hi"\nevery = 1' in render_config(config)
    # a table for an engine that does not run is checked and kept; a running engine without one gets its defaults
    assert load_config(_toml(tmp_path, "[engines.curiosity]\nreward = 0.5\n")).engines.settings("curiosity") == CuriosityConfig(0.5)
    assert load_config(_toml(tmp_path, '[engines]\nextra = ["curiosity"]\n')).engines.settings("curiosity") == CuriosityConfig()


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (f'[engines]\nextra = ["{SPEC}"]\n\n[engines.my-engine]\ngreting = "hi"\n',
         "[engines.my-engine] has unknown key 'greting' (did you mean 'greeting'?); known keys: greeting, every"),
        (f'[engines]\nextra = ["{SPEC}"]\n\n[engines.my-engine]\nevery = "often"\n',
         "[engines.my-engine] every must be an integer, got 'often' (string)"),
        ("[engines.curiosity]\nreward = true\n", "[engines.curiosity] reward must be a number, got True (boolean)"),
        ("[engines.curiosty]\nreward = 1.0\n", "[engines.curiosty] names no engine (did you mean 'curiosity'?)"),
        ("[engines]\ncuriosity_reward = 0.2\n", "[engines] curiosity_reward has moved to the engine's own table"),
        ('[engines]\nextra = ["curiosty"]\n', "engines.extra: unknown engine 'curiosty' (did you mean 'curiosity'?)"),
        ("[engines]\nintervl_seconds = 2.0\n", "[engines] has unknown key 'intervl_seconds' (did you mean 'interval_seconds'?)"),
    ],
)
def test_a_bad_engine_table_is_one_line_naming_the_file(tmp_path, body: str, message: str) -> None:
    path = _toml(tmp_path, body)
    with pytest.raises(ConfigError) as caught:
        load_config(path)
    text = str(caught.value)
    assert message in text and path.name in text and "\n" not in text


# ---------------------------------------------------------------------- headers of the older form


def test_an_old_header_is_read_into_the_new_form() -> None:
    base = load_config("baseline").to_dict()
    old = dict(base, engines={"extra": ["curiosity"], "interval_seconds": 1.0, "curiosity_reward": 0.3})
    config = config_from_dict(old)
    assert config.engines.settings("curiosity") == CuriosityConfig(0.3)
    assert config.to_dict()["engines"] == {"extra": ["curiosity"], "interval_seconds": 1.0, "curiosity": {"reward": 0.3}}
    unused = dict(base, engines={"extra": [], "interval_seconds": 1.0, "curiosity_reward": 0.3})
    assert config_from_dict(unused).engines.tables == (), "a setting of an engine that did not run is dropped"
    new = load_config("baseline").to_dict()
    assert upgrade_header_config(new) is new, "a header of the present form is left as it is"


V1_LOGS = Path(__file__).resolve().parents[1] / "recorders" / "data" / "v1"
"""The shipped logs as they were before the msgspec codec re-shipped them (schema version 1)."""


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_headers_keep_their_bytes_and_run_ids(name: str) -> None:
    """The shipped logs of schema version 1 (kept as fixtures) were recorded with
    ``engines.curiosity_reward``: their header reads into the present form and their run id stays
    the hash of the logged config."""
    path = V1_LOGS / f"{name}.mcap"
    header = open_log(path).header
    assert "curiosity_reward" in header.config["engines"]
    upgraded = upgrade_header_config(dict(header.config))
    assert config_from_dict(dict(header.config)).to_dict() == upgraded
    assert derived_run_id(header.experiment, dict(header.config), header.seed, header.body_sha256) == header.run_id


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_headers_are_of_the_present_form(name: str) -> None:
    """The shipped logs (re-recorded for issue 12) carry the present form: no upgrade changes
    them, they read back to the same config, and their run id is the hash of the logged config."""
    path = LOGS_DIR / f"{name}.mcap"
    header = open_log(path).header
    assert "curiosity_reward" not in header.config["engines"]
    assert header.config["decision"]["threshold_reading"] == "pseudocode"
    assert upgrade_header_config(dict(header.config)) == header.config
    assert config_from_dict(dict(header.config)).to_dict() == header.config
    assert derived_run_id(header.experiment, dict(header.config), header.seed, header.body_sha256) == header.run_id


def test_a_header_from_before_the_threshold_reading_reads_as_prose() -> None:
    """Runs recorded before decision.threshold_reading followed the prose (a path beats -1)."""
    base = load_config("baseline").to_dict()
    old = dict(base, decision={k: v for k, v in base["decision"].items() if k != "threshold_reading"})
    assert config_from_dict(old).decision.threshold_reading == "prose"
    assert upgrade_header_config(old)["decision"]["threshold_reading"] == "prose"
    assert "threshold_reading" not in old["decision"], "the logged dict itself is not changed"


# ---------------------------------------------------------------------- a third-party engine, end to end


def test_an_engine_from_another_package_records_and_replays_through_config(tmp_path, neo4j_driver, neo4j_settings, cleanup) -> None:
    path = _toml(tmp_path, f'[engines]\nextra = ["{SPEC}"]\n\n[engines.my-engine]\ngreeting = "plugged in"\nevery = 2\n')
    config = resolve_config(str(path), sim_seconds=5, tutor="none")
    db = neo4j_settings.database
    out = tmp_path / "plugin.mcap"
    result = record(config, 3, out=out, driver=neo4j_driver, database=db, handle_sigint=False)
    cleanup.append(result.header.run_id)
    assert result.header.config["engines"]["extra"] == [SPEC]
    assert result.header.config["engines"]["my-engine"] == {"greeting": "plugged in", "every": 2}
    events, status = read_events(out)
    assert status.complete
    made = [e for e in events if isinstance(e, MacroActionCreated) and e.engine == "my-engine"]
    assert [e.t_ns for e in made] == [2 * 10**9, 4 * 10**9], "every second tick of its 1 s timer"
    assert all(e.calls[0].params["text"].startswith("plugged in at ") for e in made)
    ran = {e.action_id for e in events if isinstance(e, MicroActionExecuted) and e.function == "function_0001"}
    assert ran & {e.action_id for e in made}
    again = replay(out, driver=neo4j_driver, database=db)
    assert again.ok and again.compared == len(events)
