"""Every micro-action on the real Atlas body, pain at and beyond each range limit, and refusals."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mhbp.body import Controller, load_body
from mhbp.body.perception import channels
from mhbp.config.model import MicroActionsSection, RunConfig
from mhbp.errors import MicroActionError
from mhbp.ids import IdCounter
from recorders.events import MicroActionExecuted, MicroCall, PerceptionRecorded

MICRO_NS = 250_000_000  # run.micro_action_seconds = 0.25 by default


def make(**micro: object) -> Controller:
    config = RunConfig(micro_actions=dataclasses.replace(MicroActionsSection(), **micro))
    return Controller(load_body("atlas"), config)


@pytest.fixture(scope="module")
def atlas() -> Controller:
    """One controller shared by tests that only check events, not the body's state history."""
    return make()


def run(c: Controller, function: str, seed: int = 0, ids: IdCounter | None = None, **params: object) -> list:
    return c.execute(5, 0, MicroCall(function, dict(params)), np.random.default_rng(seed), ids or IdCounter())


def ctrl_of(c: Controller, motor: str) -> float:
    return float(c.body.data.ctrl[c.body.joint(motor).actuator_id])


def test_0001_prints_and_moves_nothing(caplog: pytest.LogCaptureFixture) -> None:
    c = make()
    before = c.body.data.ctrl.copy()
    with caplog.at_level("INFO", logger="mhbp.body"):
        (event,) = run(c, "function_0001", text="hello body")
    assert isinstance(event, MicroActionExecuted)
    assert event.params == {"text": "hello body"} and event.direction == "out" and event.t_ns == 0
    assert "hello body" in caplog.text
    assert np.array_equal(c.body.data.ctrl, before)
    assert c.time_ns == MICRO_NS


def test_0002_sets_the_absolute_position_times_multiplier() -> None:
    c = make()
    (event,) = run(c, "function_0002", motor="RArmElx", position=-0.5, multiplier=2)
    assert (event.joint, event.commanded, event.applied, event.pain) == ("RArmElx", -1.0, -1.0, False)
    assert event.params == {"motor": "RArmElx", "position": -0.5, "multiplier": 2.0}
    assert ctrl_of(c, "RArmElx") == -1.0 and c.remembered("RArmElx") == -1.0
    c.advance(1.0)
    assert c.measured("RArmElx") == pytest.approx(-1.0, abs=0.05)


def test_0002_multiplier_defaults_to_one(atlas: Controller) -> None:
    (event,) = run(atlas, "function_0002", motor="NeckAy", position=0.3)
    assert event.params["multiplier"] == 1.0 and event.applied == pytest.approx(0.3)


@pytest.mark.parametrize("sensor", ["InnerEarGyro", "Accelerometer", "InertialUnit", "Gps", "DistanceSensor"])
def test_0003_reads_each_sensor_into_named_perceptions(atlas: Controller, sensor: str) -> None:
    ids = IdCounter(start=100)
    events = run(atlas, "function_0003", ids=ids, sensor=sensor)
    executed, *perceptions = events
    assert executed.function == "function_0003" and executed.direction == "in"
    names = channels(atlas.body.sensors[sensor])
    assert [p.name for p in perceptions] == names
    assert [p.perception_id for p in perceptions] == list(range(100, 100 + len(names)))
    assert all(isinstance(p, PerceptionRecorded) and p.action_id == 5 and p.source == "sensor" for p in perceptions)
    assert all(math.isfinite(p.value) for p in perceptions)


def test_0003_sensor_values_mean_what_they_say() -> None:
    c = make()
    ids, rng = IdCounter(), np.random.default_rng(0)
    values = {}
    for sensor in ("Gps", "InertialUnit", "Accelerometer", "DistanceSensor"):
        for e in c.execute(1, 0, MicroCall("function_0003", {"sensor": sensor}), rng, ids)[1:]:
            values[e.name] = e.value
    assert values["Gps.z"] == pytest.approx(c.site_position("imu")[2], abs=0.01)
    assert abs(values["InertialUnit.w"]) == pytest.approx(1.0, abs=0.01)  # standing upright
    assert values["Accelerometer.z"] == pytest.approx(9.81, abs=0.5)  # gravity, felt upward
    assert 0.5 < values["DistanceSensor"] < 10.0  # looks down at the floor ahead


def test_0003_camera_is_a_grid_of_mean_intensities(atlas: Controller) -> None:
    executed, *cells = run(atlas, "function_0003", sensor="LeftEye")
    assert [p.name for p in cells] == [f"LeftEye.r{r}c{c}" for r in range(3) for c in range(3)]
    assert all(0.0 <= p.value <= 1.0 for p in cells)
    # the sky (top row) and the floor (bottom row) differ: the picture was really rendered
    assert abs(cells[1].value - cells[7].value) > 0.02


def test_0004_waits_the_seconds_on_top_of_the_slice() -> None:
    c = make(wait_seconds=0.5)
    (e1,) = run(c, "function_0004", seconds=1.0)
    assert c.time_ns == MICRO_NS + 1_000_000_000 and e1.params == {"seconds": 1.0}
    (e2,) = run(c, "function_0004")
    assert e2.params == {"seconds": 0.5} and e2.t_ns == MICRO_NS + 1_000_000_000
    assert c.time_ns == 2 * MICRO_NS + 1_500_000_000


def test_0005_perceives_the_remembered_position() -> None:
    c = make()
    run(c, "function_0002", motor="LArmShx", position=0.7)
    executed, perception = run(c, "function_0005", ids=IdCounter(start=9), motor="LArmShx")
    assert executed.direction == "in" and executed.joint == "LArmShx"
    assert (perception.name, perception.value, perception.perception_id, perception.source) == ("LArmShx", 0.7, 9, "motor")
    assert perception.action_id == 5


def test_0006_sets_every_motor_to_default() -> None:
    c = make()
    for motor, position in (("RArmShx", -1.0), ("LLegKny", 0.4), ("NeckAy", 0.5)):
        run(c, "function_0002", motor=motor, position=position)
    (event,) = run(c, "function_0006")
    assert event.function == "function_0006" and event.direction == "out"
    for motor in c.motors:
        assert ctrl_of(c, motor) == c.defaults[motor]
        assert c.remembered(motor) == c.defaults[motor]


def test_0007_thesis_bug_keeps_stale_memory() -> None:
    c = make(f0007_keeps_position=False)
    (first,) = run(c, "function_0007", motor="RArmShx", delta=-0.3)
    (second,) = run(c, "function_0007", motor="RArmShx", delta=-0.3)
    assert first.commanded == pytest.approx(-0.3) and second.commanded == pytest.approx(-0.3)
    assert ctrl_of(c, "RArmShx") == pytest.approx(-0.3)  # the motor did move …
    assert run(c, "function_0005", motor="RArmShx")[1].value == 0.0  # … but memory says default


def test_0007_fixed_moves_relative_to_the_new_position() -> None:
    c = make(f0007_keeps_position=True)
    run(c, "function_0007", motor="RArmShx", delta=-0.3)
    (second,) = run(c, "function_0007", motor="RArmShx", delta=-0.3)
    assert second.commanded == pytest.approx(-0.6) and ctrl_of(c, "RArmShx") == pytest.approx(-0.6)
    assert run(c, "function_0005", motor="RArmShx")[1].value == pytest.approx(-0.6)


def test_0007_perceives_when_configured() -> None:
    c = make(f0007_keeps_position=True, f0007_perceives=True)
    executed, perception = run(c, "function_0007", ids=IdCounter(start=3), motor="LArmElx", delta=0.4)
    assert executed.pain is False and executed.applied == pytest.approx(0.4)
    assert (perception.name, perception.value, perception.perception_id) == ("LArmElx", pytest.approx(0.4), 3)


def test_random_parameters_are_drawn_from_the_given_generator(atlas: Controller) -> None:
    spec = {"random": "uniform", "low": -0.4, "high": 0.2}
    a = atlas.execute(1, 0, MicroCall("function_0002", {"motor": "NeckAy", "position": spec}), np.random.default_rng(7), IdCounter())
    b = atlas.execute(1, 0, MicroCall("function_0002", {"motor": "NeckAy", "position": spec}), np.random.default_rng(7), IdCounter())
    expected = float(np.random.default_rng(7).uniform(-0.4, 0.2))
    assert a[0].params["position"] == b[0].params["position"] == expected
    assert -0.4 <= expected <= 0.2


def test_disabled_call_does_nothing_and_takes_no_time(atlas: Controller) -> None:
    before = atlas.time_ns
    call = MicroCall("function_0002", {"motor": "NeckAy", "position": 0.9}, enabled=False)
    assert atlas.execute(1, 0, call, np.random.default_rng(0), IdCounter()) == []
    assert atlas.time_ns == before


def test_pain_at_and_beyond_every_range_limit() -> None:
    c = make(f0007_keeps_position=True)
    rng, ids = np.random.default_rng(0), IdCounter()
    for motor in c.motors:
        lo, hi = c.ranges[motor]
        for position, pain, applied in ((lo, False, lo), (hi, False, hi), (lo - 0.1, True, lo), (hi + 0.1, True, hi)):
            (e,) = c.execute(1, 0, MicroCall("function_0002", {"motor": motor, "position": position}), rng, ids)
            assert (e.commanded, e.applied, e.pain) == (position, applied, pain), (motor, position)
            assert ctrl_of(c, motor) == applied
        # relative moves: from hi, +0 is painless, +0.2 is beyond the limit
        (e,) = c.execute(1, 0, MicroCall("function_0007", {"motor": motor, "delta": 0.0}), rng, ids)
        assert e.pain is False and e.applied == hi
        (e,) = c.execute(1, 0, MicroCall("function_0007", {"motor": motor, "delta": 0.2}), rng, ids)
        assert e.pain is True and e.applied == hi and e.commanded == pytest.approx(hi + 0.2)
        c.execute(1, 0, MicroCall("function_0006", {}), rng, ids)


BAD_CALLS = [
    (MicroCall("function_0099", {}), "unknown micro-action 'function_0099'"),
    (MicroCall("function_0002", {"motor": "RArmElbow", "position": 1.0}), "no motor 'RArmElbow'"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": "1.0"}), "must be a number"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": True}), "must be a number"),
    (MicroCall("function_0002", {"motor": 3, "position": 1.0}), "must be a string"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": float("nan")}), "finite"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": 1.0, "multiplier": float("inf")}), "finite"),
    (MicroCall("function_0002", {"motor": "RArmEly"}), "needs parameter 'position'"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": 1.0, "speed": 2}), "no parameter 'speed'"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": {"random": "normal", "low": 0, "high": 1}}), "random spec"),
    (MicroCall("function_0002", {"motor": "RArmEly", "position": {"random": "uniform", "low": 2, "high": 1}}), "above high"),
    (MicroCall("function_0003", {"sensor": "Gsp"}), "no sensor 'Gsp'"),
    (MicroCall("function_0004", {"seconds": -1.0}), r"\[0, 60\]"),
    (MicroCall("function_0007", {"motor": "RArmEly", "delta": None}), "must be a number"),
]


@pytest.mark.parametrize(("bad", "message"), BAD_CALLS)
def test_bad_call_in_a_macro_is_refused_before_anything_moves(bad: MicroCall, message: str) -> None:
    c = make()
    good = MicroCall("function_0002", {"motor": "RArmShx", "position": -1.0})
    ids = IdCounter()
    before = (c.body.data.qpos.tobytes(), c.body.data.ctrl.tobytes(), c.time_ns)
    with pytest.raises(MicroActionError, match=message):
        c.validate([good, bad])
    with pytest.raises(MicroActionError, match=message):
        c.execute(1, 1, bad, np.random.default_rng(0), ids)
    assert (c.body.data.qpos.tobytes(), c.body.data.ctrl.tobytes(), c.time_ns) == before
    assert ids.peek == 1 and c.remembered("RArmShx") == 0.0


def test_run_config_restricts_functions_and_motors() -> None:
    c = make(enabled=("function_0002", "function_0005"), out_motors=("RArmShx",), in_motors=("RArmShx",))
    c.validate([MicroCall("function_0002", {"motor": "RArmShx", "position": 0.1})])
    with pytest.raises(MicroActionError, match="function_0006 is not enabled"):
        c.validate([MicroCall("function_0006", {})])
    with pytest.raises(MicroActionError, match="may not use motor 'LArmShx'"):
        c.validate([MicroCall("function_0002", {"motor": "LArmShx", "position": 0.1})])
    with pytest.raises(MicroActionError, match="may not use motor 'NeckAy'"):
        c.validate([MicroCall("function_0005", {"motor": "NeckAy"})])


def test_time_is_whole_steps_in_integer_nanoseconds() -> None:
    config = RunConfig(run=dataclasses.replace(RunConfig().run, timestep=0.005, micro_action_seconds=0.1))
    c = Controller(load_body("atlas"), config)
    assert c.body.model.opt.timestep == 0.005
    run(c, "function_0001", text="tick")
    c.advance(0.011)  # 2.2 steps: rounded to 2 whole steps
    assert isinstance(c.time_ns, int)
    assert c.time_ns == 100_000_000 + 2 * 5_000_000
