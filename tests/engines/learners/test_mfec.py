"""The ``mfec`` learner: the episodic buffer (exact match, kNN, capacity), returns, and its tick on a toy arm."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.engines.learners.mfec import EpisodicBuffer, MfecConfig, MfecEngine
from mhbp.registry import ENGINES
from tests.engines.learners.toy_arm import ToyRun, context


def test_registered_by_name() -> None:
    assert ENGINES.get("mfec") is MfecEngine


def test_an_empty_buffer_is_worth_trying_first() -> None:
    assert EpisodicBuffer(2, 10).estimate(np.zeros(2), 3, 1e-6) == float("inf")


def test_an_exact_match_keeps_the_best_return_seen() -> None:
    buffer = EpisodicBuffer(2, 10)
    buffer.write(np.array([0.5, 0.5]), 3.0, 1e-6)
    buffer.write(np.array([0.5, 0.5 + 1e-9]), 1.0, 1e-6)
    assert len(buffer) == 1 and buffer.estimate(np.array([0.5, 0.5]), 3, 1e-6) == 3.0
    buffer.write(np.array([0.5, 0.5]), 7.0, 1e-6)
    assert len(buffer) == 1 and buffer.estimate(np.array([0.5, 0.5]), 3, 1e-6) == 7.0


def test_an_unseen_state_gets_the_mean_of_its_k_nearest() -> None:
    buffer = EpisodicBuffer(1, 10)
    for x, value in ((0.0, 1.0), (0.1, 2.0), (0.2, 4.0), (0.9, 100.0)):
        buffer.write(np.array([x]), value, 1e-6)
    assert buffer.estimate(np.array([0.12]), 3, 1e-6) == pytest.approx((1.0 + 2.0 + 4.0) / 3)
    assert buffer.estimate(np.array([0.12]), 1, 1e-6) == pytest.approx(2.0)
    assert buffer.estimate(np.array([0.12]), 50, 1e-6) == pytest.approx(107.0 / 4)


def test_a_full_buffer_forgets_its_oldest_state() -> None:
    buffer = EpisodicBuffer(1, 3)
    for x in range(5):
        buffer.write(np.array([float(x)]), float(x), 1e-6)
    assert buffer.keys[:, 0].tolist() == [2.0, 3.0, 4.0] and buffer.returns.tolist() == [2.0, 3.0, 4.0]


def test_a_return_is_the_discounted_sum_over_the_horizon() -> None:
    engine = MfecEngine(context(0, MfecConfig(joints=("RArmShx",), horizon=3, gamma=0.5)))
    state = np.array([0.0])
    for reward in (0.0, 10.0, 10.0, 10.0):
        engine.decide(state, epsilon=0.0)
        engine.learn(reward, state, surprised=False)
    # the first decision's return: 0 + 0.5*10 + 0.25*10, written to the buffer of the action it took
    written = [(i, b.returns.tolist()) for i, b in enumerate(engine.buffers) if len(b)]
    assert any(values and values[0] == pytest.approx(7.5) for _, values in written), written


def test_a_perceived_reset_ends_the_returns_and_drops_the_decision_it_interrupted() -> None:
    engine = MfecEngine(context(0, MfecConfig(joints=("RArmShx",), horizon=100, gamma=1.0)))
    state = np.array([0.0])
    for reward in (10.0, 10.0):
        engine.decide(state, epsilon=0.0)
        engine.decided_last = True
        engine.learn(reward, state, surprised=False)
    engine.decide(state, epsilon=0.0)
    engine.learn(0.0, None, surprised=True)
    sizes = sum(len(b) for b in engine.buffers)
    assert sizes <= 2 and not engine._open
    stored = sorted(v for b in engine.buffers for v in b.returns.tolist())
    assert stored[-1] == pytest.approx(20.0)


def test_same_stream_same_moves_other_stream_other_moves() -> None:
    def moves(seed: int) -> list:
        return [m.calls for m in ToyRun(MfecEngine(context(seed, MfecConfig())), seed=0).run(120).macros]

    assert moves(2) == moves(2)
    assert moves(2) != moves(3)


def test_every_decision_is_one_relative_move_of_a_right_arm_joint() -> None:
    run = ToyRun(MfecEngine(context(4, MfecConfig(look=False))), seed=4).run(60)
    decisions = [m for m in run.macros[1:] if len(m.calls) == 1]
    assert len(decisions) > 90 and all(m.engine == "mfec" for m in decisions)
    assert {m.calls[0].function for m in decisions} == {"function_0007"}


def test_learns_the_toy_task() -> None:
    gains = []
    for seed in range(3):
        run = ToyRun(MfecEngine(context(seed, MfecConfig())), seed=seed).run(600)
        gains.append(run.time_on_task(slice(-5, None)) - run.time_on_task(slice(0, 5)))
    assert sum(g > 0.2 for g in gains) >= 2, gains
