"""Pure logic of the projectors (no server): chain planning, rows, parameters, header checks."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.errors import LogError, LogVersionError
from projections._chain import plan_chain
from projections._rows import state_row
from projections.base import check_header, parameters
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
