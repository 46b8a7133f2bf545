"""Pure logic of the projectors (no server): chain planning, rows, parameters, header checks."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.config.model import RunConfig
from mhbp.engines.decision import check_config
from mhbp.errors import ConfigError, LogError, LogVersionError
from projections.chain import plan_chain
from projections.rows import state_row
from projections.base import HEADER_DEFAULTS, PARAMETER_PATHS, check_header, graph_options, parameters
from tests.factories.synthetic import header
from recorders.events import StateCreated


def test_chain_appends_from_the_tail_in_time_order() -> None:
    plan = plan_chain((5, 3), [(9, 7), (6, 4), (6, 2)])
    assert plan.inserts == []
    assert plan.pairs == [[3, 2], [2, 4], [4, 7]]
    assert plan.tail == (9, 7)


def test_chain_without_tail_starts_at_the_first_node() -> None:
    plan = plan_chain(None, [(2, 1), (1, 9)])
    assert plan.pairs == [[9, 1]] and plan.tail == (2, 1)


def test_chain_sends_late_nodes_to_insert() -> None:
    plan = plan_chain((10, 5), [(10, 4), (3, 8), (11, 6)])
    assert plan.inserts == [8, 4]  # ascending (t_ns, id)
    assert plan.pairs == [[5, 6]] and plan.tail == (11, 6)


def test_state_row_sorts_names_with_their_values() -> None:
    e = StateCreated(t_ns=1, state_id=2, perception_ids=(5, 4), values={"b": 2.0, "a": 1.0})
    row = state_row(e)
    assert row["names"] == ["a", "b"] and row["values"] == [1.0, 2.0]


def test_parameters_read_table_11_names_from_the_config() -> None:
    cfg = header("r").config
    cfg = {**cfg, "brainstorm": {**cfg["brainstorm"], "max_size": 3}, "perception": {**cfg["perception"], "focus": ["RArmEly"]}}
    values = {p["name"]: p["value"] for p in parameters(cfg)}
    assert values["MacroActionMaxSize"] == 3 and values["PerceptionFocus"] == ["RArmEly"]
    assert sorted(values) == ["BabblingDecreaseRate", "BrainstormingPausing", "DecisionEngineStateNodes",
                              "MacroActionMaxSize", "PerceptionFocus"]


def test_header_checks() -> None:
    with pytest.raises(LogVersionError, match="schema version 5"):
        check_header(header("r", schema_version=5), "here")
    with pytest.raises(LogError, match="'../x'"):
        check_header(dataclasses.replace(header("r"), run_id="../x"), "here")
    check_header(header("ok-run_1.2"), "here")


def test_header_defaults_are_the_run_configs_defaults() -> None:
    """The projections read a header without importing the config: their defaults must be its."""
    defaults = RunConfig().to_dict()
    assert HEADER_DEFAULTS == {(s, f): defaults[s][f] for s, f in HEADER_DEFAULTS}
    assert set(PARAMETER_PATHS.values()) <= set(HEADER_DEFAULTS)


def test_sequence_rel_has_one_check_for_the_projector_and_the_decision_engine() -> None:
    assert graph_options({"graph": {"sequence_rel": "SpecificSEQUENCE"}}, "h") == ("SpecificSEQUENCE", False, False)
    for where, call in (
        ("log.mcap: run header", lambda rel: graph_options({"graph": {"sequence_rel": rel}}, "log.mcap: run header")),
        ("run config", lambda rel: check_config(dataclasses.replace(
            RunConfig(), graph=dataclasses.replace(RunConfig().graph, sequence_rel=rel)))),
    ):
        with pytest.raises(ConfigError, match=f"^{where}: graph.sequence_rel is 'NEXT'; it must be 'SEQUENCE' or"):
            call("NEXT")
