"""``[decision] memory`` / ``--memory``: a choice of how to compute, never part of the run header."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.config.schema import config_from_dict
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError
from mhbp.run.header import run_id_for
from mhbp.run.options import override
from tests.harness import invoke, run


def test_memory_is_left_out_of_the_header_and_the_run_id() -> None:
    base = RunConfig()
    neo = override(base, memory="neo4j")
    assert base.decision.memory == "inproc" and neo.decision.memory == "neo4j"
    assert "memory" not in base.to_dict()["decision"]
    assert neo.to_dict() == base.to_dict()
    assert run_id_for(neo, 1, "0" * 64) == run_id_for(base, 1, "0" * 64)
    assert config_from_dict(neo.to_dict()).decision.memory == "inproc", "a header without it means the default"


def test_a_config_file_may_choose_it_and_a_bad_value_is_named() -> None:
    chosen = config_from_dict({"decision": {"memory": "neo4j"}}, where="my.toml")
    assert chosen.decision.memory == "neo4j"
    with pytest.raises(ConfigError, match=r"--memory = 'neo4' is not a memory backend.*did you mean 'neo4j'"):
        override(RunConfig(), memory="neo4")
    from mhbp.engines.decision import check_config

    bad = dataclasses.replace(RunConfig(), decision=dataclasses.replace(RunConfig().decision, memory="sql"))
    with pytest.raises(ConfigError, match="decision.memory = 'sql'"):
        check_config(bad)


@pytest.mark.parametrize("command", ["record", "replay"])
def test_record_and_replay_offer_memory(command: str) -> None:
    result = invoke(command, "--help")
    assert result.code == 0 and "--memory" in result.output and "inproc" in result.output


@pytest.mark.mujoco  # runs the record command (refused before the body loads)
def test_record_refuses_a_bad_memory_in_one_line(tmp_path) -> None:
    result = run("record", "baseline", "--memory", "mongo", "-o", tmp_path / "x.mcap", cwd=tmp_path)
    assert "--memory = 'mongo' is not a memory backend" in result.one_error_line()
    assert not list(tmp_path.iterdir()), "nothing was written"
