"""The thesis's "Engine X": an engine beyond the four built-in ones is one class and one
registration, named in ``engines.extra``; the loop runs it on its own timer (real MuJoCo, real Neo4j)."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.registry import ENGINES
from mhbp.errors import ConfigError
from mhbp.run.record import record, resolve_config
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, MacroActionCreated, MicroActionExecuted, MicroCall, PerceptionRecorded
from recorders.reader import read_events


class _GreeterEngine:
    """A test engine: every tick it makes a one-call macro-action that prints a greeting."""

    name = "greeter-test"

    def __init__(self, ctx) -> None:
        self.ctx = ctx

    def tick(self, now_ns: int):
        call = MicroCall("function_0001", {"text": f"hello at {now_ns}"})
        return [MacroActionCreated(t_ns=now_ns, action_id=self.ctx.ids.next(), engine=self.name, calls=(call,))]


class _NoTickEngine:
    name = "no-tick-test"

    def __init__(self, ctx) -> None:
        self.ctx = ctx


for _cls in (_GreeterEngine, _NoTickEngine):
    if _cls.name not in ENGINES:
        ENGINES.register(_cls.name, _cls)


def _config(extra: tuple[str, ...], seconds: float = 6.0):
    config = resolve_config("experiment-08", sim_seconds=seconds, tutor="none")
    return dataclasses.replace(config, engines=dataclasses.replace(config.engines, extra=extra))


def test_curiosity_rewards_each_perception_name_once(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    out = tmp_path / "curious.mcap"
    result = record(_config(("curiosity",)), 3, out=out, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id)
    try:
        events, status = read_events(out)
        assert status.complete
        intrinsic = [e for e in events if isinstance(e, FeedbackGiven) and e.source == "intrinsic"]
        assert intrinsic, "the curiosity engine gave no intrinsic reward"
        last = intrinsic[-1]
        perceived = {e.name for e in events[: events.index(last)] if isinstance(e, PerceptionRecorded)}
        reward = result.header.config["engines"]["curiosity"]["reward"]
        assert sum(e.value for e in intrinsic) == pytest.approx(reward * len(perceived))
        assert len({e.t_ns for e in intrinsic}) == len(intrinsic), "at most one reward per tick"
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)


def test_a_registered_engine_runs_on_its_timer_and_its_actions_execute(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    out = tmp_path / "greeter.mcap"
    result = record(_config(("greeter-test",), seconds=4.0), 3, out=out, driver=neo4j_driver,
                    database=neo4j_settings.database, run_id=run_id)
    try:
        events, _ = read_events(out)
        made = [e for e in events if isinstance(e, MacroActionCreated) and e.engine == "greeter-test"]
        assert made and all(e.t_ns % 10**9 == 0 for e in made), "ticks fall on its 1 s timer"
        ran = {e.action_id for e in events if isinstance(e, MicroActionExecuted) and e.function == "function_0001"}
        assert ran & {e.action_id for e in made}
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)


def test_unknown_extra_engine_is_refused_before_any_file(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    out = tmp_path / "none.mcap"
    with pytest.raises(ConfigError, match="engines.extra: unknown engine 'curiosty' \\(did you mean 'curiosity'"):
        record(_config(("curiosty",)), 3, out=out, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id)
    with pytest.raises(ConfigError, match="no tick"):
        record(_config(("no-tick-test",)), 3, out=out, driver=neo4j_driver, database=neo4j_settings.database, run_id=run_id)
    assert list(tmp_path.iterdir()) == []
