"""Understanding Engine on the real atlas body: scripted tutor, pain, painless moves, human rewards."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.body import Controller, load_body
from mhbp.config.model import RunConfig
from mhbp.seeding import named_stream
from mhbp.engines.base import EngineContext
from mhbp.engines.understanding import UnderstandingEngine
from mhbp.errors import RegistryError
from mhbp.ids import IdCounter
from recorders.events import MicroActionExecuted, MicroCall


def _with(config: RunConfig, section: str, **changes) -> RunConfig:
    return dataclasses.replace(config, **{section: dataclasses.replace(getattr(config, section), **changes)})


def _setup(config: RunConfig, seed: int = 1) -> tuple[UnderstandingEngine, Controller, IdCounter]:
    controller = Controller(load_body("atlas"), config)
    ids = IdCounter()
    ctx = EngineContext(config=config, rng=named_stream(seed, "understanding"), body=controller, ids=ids)
    return UnderstandingEngine(ctx, tutor_rng=named_stream(seed, "tutor")), controller, ids


def _move(controller: Controller, ids: IdCounter, motor: str, position: float) -> MicroActionExecuted:
    events = controller.execute(7, 0, MicroCall("function_0002", {"motor": motor, "position": position}), np.random.default_rng(0), ids)
    controller.advance(1.0)
    return next(e for e in events if isinstance(e, MicroActionExecuted))


def _hand() -> RunConfig:
    """The experiment-11 task (the default scripted tutor has none)."""
    return _with(RunConfig(), "tutor", task="right_hand_above_head")


def test_the_default_scripted_tutor_never_rewards() -> None:
    """Before experiment 11 the scripted tutor has no task: it looks, draws, and gives nothing."""
    engine, controller, ids = _setup(RunConfig())
    assert RunConfig().tutor.task == "none"
    _move(controller, ids, "RArmShx", -1.57)  # the experiment-11 task is met
    assert [fb for t in range(50) for fb in engine.scripted_check(t)] == []


def test_scripted_tutor_rewards_right_hand_above_head_only() -> None:
    engine, controller, ids = _setup(_hand())
    assert engine.scripted_check(1) == [], "hand down at the start: no reward"
    _move(controller, ids, "RArmShx", -1.57)  # arm straight up on atlas
    (reward,) = engine.scripted_check(2)
    assert reward.value == RunConfig().tutor.reward and reward.source == "tutor" and reward.reward_id >= 1


def test_scripted_tutor_sometimes_and_penalty_otherwise() -> None:
    config = _with(_hand(), "tutor", probability=0.5, penalize_otherwise=True, penalty=-10.0)
    engine, _, _ = _setup(config, seed=4)
    values = [fb.value for t in range(200) for fb in engine.scripted_check(t)]
    assert set(values) == {-10.0}, "hand down: only penalties"
    assert 60 < len(values) < 140, "about half of the looks react"
    engine, _, _ = _setup(config, seed=4)
    again = [fb.t_ns for t in range(200) for fb in engine.scripted_check(t)]
    engine, _, _ = _setup(config, seed=4)
    assert again == [fb.t_ns for t in range(200) for fb in engine.scripted_check(t)], "the tutor's stream is seeded"
    engine, _, _ = _setup(config, seed=5)
    assert again != [fb.t_ns for t in range(200) for fb in engine.scripted_check(t)]


def test_pain_only_when_recorded() -> None:
    engine, controller, ids = _setup(RunConfig())
    hurt = _move(controller, ids, "RArmShx", 3.0)
    assert hurt.pain
    assert engine.on_micro(hurt) == [], "thesis before experiment 7: pain felt, not recorded"
    engine, controller, ids = _setup(_with(RunConfig(), "pain", recorded=True, penalty=-0.5))
    hurt = _move(controller, ids, "RArmShx", 3.0)
    (fb,) = engine.on_micro(hurt)
    assert (fb.value, fb.source, fb.action_id, fb.t_ns) == (-0.5, "pain", 7, hurt.t_ns)


def test_painless_moves_rewarded_when_configured() -> None:
    engine, controller, ids = _setup(_with(RunConfig(), "pain", painless_reward=0.5))
    fine = _move(controller, ids, "RArmShx", 0.2)
    (fb,) = engine.on_micro(fine)
    assert (fb.value, fb.source) == (0.5, "painless")
    perceive = controller.execute(8, 0, MicroCall("function_0005", {"motor": "RArmShx"}), np.random.default_rng(0), ids)
    assert engine.on_micro(perceive[0]) == [], "a perception is not a move"


def test_human_reward_and_unknown_task() -> None:
    engine, _, _ = _setup(RunConfig())
    fb = engine.from_tutor(5, 10, "good")
    assert (fb.value, fb.source, fb.note, fb.t_ns) == (10.0, "tutor", "good", 5)
    with pytest.raises(RegistryError, match="did you mean 'right_hand_above_head'"):
        _setup(_with(RunConfig(), "tutor", task="right_hand_above_hed"))


def test_a_body_without_the_task_sites_is_refused_up_front(tmp_path) -> None:
    from mhbp.errors import BodyError

    arm = tmp_path / "arm.xml"
    arm.write_text(
        '<mujoco model="arm"><worldbody><body name="b" pos="0 0 0.5">'
        '<joint name="shoulder" type="hinge" axis="0 1 0" range="-1.5 1.5" limited="true"/>'
        '<geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.04" mass="1"/></body></worldbody>'
        '<actuator><position name="a" joint="shoulder" kp="50"/></actuator></mujoco>'
    )
    config = _hand()
    controller = Controller(load_body(str(arm)), config)
    ctx = EngineContext(config=config, rng=named_stream(1, "understanding"), body=controller, ids=IdCounter())
    with pytest.raises(BodyError, match="needs site\\(s\\) right_hand, head"):
        UnderstandingEngine(ctx)
    human = _with(config, "tutor", kind="human")
    UnderstandingEngine(dataclasses.replace(ctx, config=human))  # a human tutor needs no sites
