"""Macro-actions: the fig. 15 JSON form validated, the fig. 16 source form rendered (never run)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mhbp.actions.macro import direction_of, load_calls, parse_calls, to_json_value
from mhbp.actions.source import render_source
from mhbp.errors import MicroActionError
from recorders.events import MicroCall

FIG15 = [
    {"enabled": True, "function": "function_0001", "params": {"text": "RArmEly"}},
    {"enabled": True, "function": "function_0002",
     "params": {"motor": "RArmEly", "position": {"random": "uniform", "low": 0.0, "high": 1.0}, "multiplier": 5}},
]


def test_parse_fig15_json_into_calls_and_back() -> None:
    calls = parse_calls(json.loads(json.dumps(FIG15)))
    assert calls == (
        MicroCall("function_0001", {"text": "RArmEly"}, True),
        MicroCall("function_0002", {"motor": "RArmEly", "position": {"random": "uniform", "low": 0.0, "high": 1.0},
                                    "multiplier": 5}, True),
    )
    assert to_json_value(calls) == FIG15


def test_enabled_defaults_to_true_and_params_to_empty() -> None:
    (call,) = parse_calls([{"function": "function_0006"}])
    assert call == MicroCall("function_0006", {}, True)


@pytest.mark.parametrize(("value", "message"), [
    ({"function": "function_0006"}, "expected a JSON list"),
    (["function_0006"], "expected an object"),
    ([{"action": "self.function_0002(param1)", "function": "function_0002"}], r"unknown key\(s\) \['action'\]"),
    ([{"params": {}}], "missing 'function'"),
    ([{"function": "function_0006", "enabled": "yes"}], "'enabled' must be true or false"),
    ([{"function": 6}], "'function' must be a string"),
    ([{"function": "function_0008"}], "unknown micro-action 'function_0008'"),
    ([{"function": "function_0006"}, {"function": "function_0002", "params": {"motor": "RArmEly", "position": "random.random()"}}],
     "call 1: function_0002.position must be a number"),
])
def test_bad_json_is_refused_with_its_place(value: object, message: str) -> None:
    with pytest.raises(MicroActionError, match=message):
        parse_calls(value)


def test_load_calls_reports_missing_and_invalid_files(tmp_path: Path) -> None:
    with pytest.raises(MicroActionError, match="does not exist"):
        load_calls(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("[{")
    with pytest.raises(MicroActionError, match="not valid JSON"):
        load_calls(bad)


def test_render_source_is_the_fig16_form() -> None:
    calls = parse_calls(FIG15) + (MicroCall("function_0007", {"motor": "RArmEly", "delta": -0.25}, enabled=False),)
    assert render_source(calls) == (
        'text = "RArmEly"\n'
        "self.function_0001(text)\n"
        'motor = "RArmEly"\n'
        "position = random.uniform(0.0, 1.0)\n"
        "multiplier = 5\n"
        "self.function_0002(motor, position, multiplier)\n"
        "# disabled:\n"
        '# motor = "RArmEly"\n'
        "# delta = -0.25\n"
        "# self.function_0007(motor, delta)\n"
    )
    assert render_source(()) == ""


def test_render_source_quotes_text_safely() -> None:
    text = 'say "hi"\nimport os'
    source = render_source((MicroCall("function_0001", {"text": text}),))
    assert source.splitlines()[0] == 'text = "say \\"hi\\"\\nimport os"'
    assert json.loads(source.splitlines()[0].removeprefix("text = ")) == text


def test_direction_of() -> None:
    perceive = MicroCall("function_0005", {"motor": "NeckAy"})
    sense = MicroCall("function_0003", {"sensor": "Gps"})
    move = MicroCall("function_0002", {"motor": "NeckAy", "position": 0.1})
    assert direction_of((perceive, sense)) == "in"
    assert direction_of((move,)) == "out"
    assert direction_of((move, perceive)) == "mixed"
    assert direction_of((MicroCall("function_0002", {}, enabled=False), perceive)) == "in"


def test_nothing_in_the_body_package_executes_text() -> None:
    package = Path(__file__).resolve().parents[2] / "mhbp"
    for source in package.rglob("*.py"):
        text = source.read_text()
        assert "exec(" not in text and "eval(" not in text, source
