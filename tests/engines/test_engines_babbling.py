"""Babbling Engine on the real atlas body: fig. 32 repeat mode, the in/out modes, motor limits."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.body import Controller, load_body
from mhbp.config.model import RunConfig
from mhbp.seeding import named_stream
from mhbp.engines.babbling import BabblingEngine
from mhbp.engines.base import EngineContext
from mhbp.errors import ConfigError
from mhbp.ids import IdCounter
from recorders.events import MacroActionCreated


@pytest.fixture(scope="module")
def body():
    return load_body("atlas")


def _engine(body, config: RunConfig, seed: int = 3) -> BabblingEngine:
    controller = Controller(body, config)
    ctx = EngineContext(config=config, rng=named_stream(seed, "babbling"), body=controller, ids=IdCounter())
    return BabblingEngine(ctx)


def _with(config: RunConfig, section: str, **changes) -> RunConfig:
    return dataclasses.replace(config, **{section: dataclasses.replace(getattr(config, section), **changes)})


def test_repeat_mode_repeats_one_call_n_times(body) -> None:
    engine = _engine(body, RunConfig())
    sizes = set()
    for t in range(30):
        (event,) = engine.babble(t)
        assert isinstance(event, MacroActionCreated) and event.engine == "babbling"
        assert all(c == event.calls[0] for c in event.calls), "fig. 32: the same micro-action with the same parameters"
        assert 2 <= len(event.calls) <= 5
        sizes.add(len(event.calls))
        engine.ctx.body.validate(event.calls)
    assert len(sizes) > 1, "n is drawn from [min_repeat, max_repeat]"


def test_same_seed_same_babbles_and_other_seed_differs(body) -> None:
    one, two, other = (_engine(body, RunConfig(), seed=s) for s in (5, 5, 6))
    runs = [[e.babble(t)[0].calls for t in range(10)] for e in (one, two, other)]
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


def test_in_out_mode_out_repeats_one_function_with_fresh_values(body) -> None:
    config = _with(RunConfig(), "babbling", mode="in_out")
    engine = _engine(body, config)
    for t in range(10):
        (event,) = engine.babble(t, direction="out")
        functions = {c.function for c in event.calls}
        motors = {c.params.get("motor") for c in event.calls}
        assert len(functions) == 1 and len(motors) == 1
        assert event.direction == "out"
        if functions & {"function_0002", "function_0007"}:
            values = [c.params.get("position", c.params.get("delta")) for c in event.calls]
            assert len(set(values)) == len(values), "different random parameter values each time"


def test_in_babble_combines_different_perceptions_focus_first(body) -> None:
    config = _with(_with(RunConfig(), "babbling", mode="in_out", min_repeat=4, max_repeat=4), "perception", focus=("RArmShx", "RArmEly"))
    engine = _engine(body, config)
    for t in range(10):
        (event,) = engine.babble(t, direction="in")
        assert event.direction == "in"
        targets = [c.params.get("motor") or c.params.get("sensor") for c in event.calls]
        assert len(targets) == len(set(targets)) == 4, "different perceptions"
        motors = [c.params["motor"] for c in event.calls if "motor" in c.params]
        assert motors[: len(set(motors) & {"RArmShx", "RArmEly"})] == [m for m in ("RArmShx", "RArmEly") if m in motors]


def test_extra_perceptions_of_a_given_size(body) -> None:
    engine = _engine(body, _with(RunConfig(), "micro_actions", enabled=("function_0002", "function_0005")))
    (event,) = engine.babble(0, direction="in", size=7)
    assert [c.function for c in event.calls] == ["function_0005"] * 7
    assert len({c.params["motor"] for c in event.calls}) == 7


def test_respects_enabled_and_out_motors(body) -> None:
    config = _with(RunConfig(), "micro_actions", enabled=("function_0002", "function_0007", "function_0005"), out_motors=("RArmShx", "RArmEly"))
    engine = _engine(body, config)
    seen = set()
    for t in range(40):
        (event,) = engine.babble(t)
        for call in event.calls:
            seen.add(call.function)
            assert call.function in config.micro_actions.enabled
            if call.function != "function_0005":
                assert call.params["motor"] in ("RArmShx", "RArmEly")
    assert seen == set(config.micro_actions.enabled)


def test_nothing_to_babble_returns_no_event(body) -> None:
    engine = _engine(body, _with(RunConfig(), "micro_actions", enabled=("function_0002",)))
    assert engine.babble(0, direction="in") == []


def test_unknown_motor_in_config_is_refused_with_a_suggestion(body) -> None:
    with pytest.raises(ConfigError, match="RArmShx"):
        _engine(body, _with(RunConfig(), "micro_actions", out_motors=("RArmShz",)))
