"""The ``qtable`` learner: binning, the Q-learning step, and its tick on a toy arm (no MuJoCo)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.engines.learners.arm import RIGHT_ARM
from mhbp.engines.learners.qtable import QTable, QTableConfig, QTableEngine
from mhbp.registry import ENGINES
from mhbp.errors import ConfigError
from recorders.events import PerceptionRecorded
from tests.engines.learners.toy_arm import ToyRun, context

TOY = QTableConfig(joints=("RArmShx", "RArmEly"), bins=(8, 2), alpha=0.5, epsilon_half_life_seconds=60.0)
"""Settings for the toy arm, where only RArmShx matters."""


def test_registered_by_name() -> None:
    assert ENGINES.get("qtable") is QTableEngine


def test_bins_split_each_range_equally_and_keep_the_ends() -> None:
    table = QTable(np.array([-1.0, 0.0]), np.array([1.0, 3.0]), (4, 3), actions=3, q_init=0.0)
    assert table.key(np.array([-1.0, 0.0])) == (0, 0)
    assert table.key(np.array([-0.51, 0.99])) == (0, 0)
    assert table.key(np.array([-0.49, 1.01])) == (1, 1)
    assert table.key(np.array([0.0, 2.0])) == (2, 2)
    assert table.key(np.array([1.0, 3.0])) == (3, 2)
    assert table.key(np.array([5.0, -5.0])) == (3, 0)


def test_one_bin_leaves_a_joint_out_of_the_state() -> None:
    table = QTable(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), (2, 1), actions=2, q_init=0.0)
    assert table.key(np.array([0.5, -0.9])) == table.key(np.array([0.5, 0.9])) == (1, 0)


def test_the_q_step_moves_towards_reward_plus_discounted_best_next_value() -> None:
    table = QTable(np.array([0.0]), np.array([1.0]), (2,), actions=2, q_init=1.0)
    table.values((1,))[1] = 6.0
    error = table.update((0,), 0, reward=2.0, next_key=(1,), alpha=0.5, gamma=0.5)
    assert error == pytest.approx(2.0 + 0.5 * 6.0 - 1.0)
    assert table.values((0,)).tolist() == pytest.approx([1.0 + 0.5 * 4.0, 1.0])
    assert len(table) == 2


def test_unequal_bins_and_joints_are_refused() -> None:
    with pytest.raises(ConfigError, match=r"bins must give one count >= 1 per joint \(2 joints\), got \[3\]"):
        QTableEngine(context(0, dataclasses.replace(TOY, bins=(3,))))


def test_first_macro_perceives_the_joints_of_the_state_then_each_decision_is_one_relative_move() -> None:
    settings = QTableConfig(joints=RIGHT_ARM, bins=(2, 3, 2, 2, 1, 1), delta=0.4, look=False)
    run = ToyRun(QTableEngine(context(3, settings)), seed=3).run(60)
    first = run.macros[0]
    assert [c.function for c in first.calls] == ["function_0007"] + ["function_0005"] * 3
    assert first.calls[0].params == {"motor": RIGHT_ARM[0], "delta": 0.0}
    assert [c.params["motor"] for c in first.calls[1:]] == list(RIGHT_ARM[1:4])
    perceived = {c.params["motor"] for m in run.macros for c in m.calls if c.function == "function_0005"}
    assert set(RIGHT_ARM[1:4]) <= perceived <= set(RIGHT_ARM[:4]), "a joint with one bin is never read by function_0005"
    decisions = [m for m in run.macros[1:] if len(m.calls) == 1]
    assert len(decisions) > 90
    assert {c.function for m in decisions for c in m.calls} == {"function_0007"}
    assert {abs(m.calls[0].params["delta"]) for m in decisions} == {0.0, 0.4}
    assert all(m.engine == "qtable" and m.direction == "out" for m in decisions)


def test_after_each_reset_the_learner_perceives_the_stale_joints_before_deciding_again() -> None:
    settings = QTableConfig(joints=RIGHT_ARM, bins=(2,) * 6, look=False)
    run = ToyRun(QTableEngine(context(1, settings)), seed=1).run(100)
    sweeps = [m for m in run.macros[1:] if len(m.calls) > 1]
    assert 4 <= len(sweeps) <= 5  # one per reset (at 20, 40, 60, 80 s), unless a reset left the moved joint as predicted
    for sweep in sweeps:  # the five joints other than the one whose reading was the surprise
        assert sweep.direction == "mixed" and len(sweep.calls) == 5
        assert sweep.calls[0].params["delta"] == 0.0
        assert len({c.params["motor"] for c in sweep.calls}) == 5


def test_with_look_each_decision_also_reads_another_joint_of_the_state_in_turn() -> None:
    settings = QTableConfig(joints=RIGHT_ARM, bins=(2, 3, 2, 2, 1, 1), delta=0.4, look=True)
    run = ToyRun(QTableEngine(context(2, settings)), seed=2).run(19.5)  # before the first reset
    decisions = run.macros[1:]
    assert len(decisions) > 30
    looked = []
    for m in decisions:
        move, look = m.calls
        assert move.function == "function_0007" and look.function == "function_0005"
        assert look.params["motor"] != move.params["motor"] and look.params["motor"] in RIGHT_ARM[:4]
        looked.append(look.params["motor"])
    assert set(looked) == set(RIGHT_ARM[:4])


def test_a_tick_while_its_macro_action_runs_makes_nothing() -> None:
    engine = QTableEngine(context(0, QTableConfig()))
    assert len(engine.tick(0)) == 1
    assert engine.tick(500_000_000) == []  # none of the six readings has come


def test_same_stream_same_moves_other_stream_other_moves() -> None:
    def moves(seed: int) -> list:
        return [m.calls for m in ToyRun(QTableEngine(context(seed, TOY)), seed=0).run(120).macros]

    assert moves(5) == moves(5)
    assert moves(5) != moves(6)


def test_learns_the_toy_task() -> None:
    gains = []
    for seed in range(3):
        run = ToyRun(QTableEngine(context(seed, TOY)), seed=seed).run(600)
        gains.append(run.time_on_task(slice(-5, None)) - run.time_on_task(slice(0, 5)))
    assert sum(g > 0.2 for g in gains) >= 2, gains


def test_without_f0007_perceives_the_moved_joint_is_read_by_function_0005() -> None:
    from tests.engines.learners.toy_arm import config

    run_config = config()
    run_config = dataclasses.replace(run_config, micro_actions=dataclasses.replace(run_config.micro_actions,
                                                                                   f0007_perceives=False))
    engine = QTableEngine(context(0, QTableConfig(), run_config=run_config))
    (macro,) = engine.tick(0)
    reads = [c.params["motor"] for c in macro.calls if c.function == "function_0005"]
    assert macro.calls[0].function == "function_0007" and reads[0] == macro.calls[0].params["motor"]
    assert reads == list(RIGHT_ARM) and engine.senses.pending == 6  # every joint of the default (level-field) state


def test_a_transition_across_a_perceived_reset_is_not_learnt_from() -> None:
    settings = dataclasses.replace(TOY, q_init=0.0)
    engine = QTableEngine(context(0, settings))
    state = np.array([0.0, 1.0])
    engine.decide(state, epsilon=0.0)
    engine.learn(10.0, None, surprised=True)
    assert all(not q.any() for q in engine.table._q.values())
    engine.decide(state, epsilon=0.0)
    engine.learn(10.0, state, surprised=False)
    assert sum(float(q.sum()) for q in engine.table._q.values()) == pytest.approx(settings.alpha * 10.0)


def test_the_context_is_part_of_the_state() -> None:
    """The same joint bins in two contexts (two perceived targets) are two Q-table states."""
    engine = QTableEngine(context(0, QTableConfig(joints=("RArmShx",), bins=(2,), look=False, epsilon_start=0.0,
                                                  epsilon_end=0.0)))
    keys = []
    for target in (0.5, -0.5):
        engine.on_event(0, PerceptionRecorded(t_ns=0, perception_id=1, name="Target.x", value=target, action_id=None,
                                              source="task"))
        engine.on_event(0, PerceptionRecorded(t_ns=0, perception_id=2, name="RArmShx", value=0.3, action_id=None,
                                              source="motor"))
        engine.senses.take_surprise()
        engine.decide(np.array([0.3]), 0.0)
        keys.append(engine._last[0])
    assert keys[0][1:] == keys[1][1:] and keys[0][0] != keys[1][0]
    assert len(engine.table) == 2
