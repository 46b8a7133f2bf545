"""The merged-state transition model on pure data: mean rewards, credit, prioritised sweeping,
reward categories and the cost of doing nothing."""

from __future__ import annotations

import numpy as np
import pytest

from mhbp.engines.graph.model import TransitionModel


def model(**kw) -> TransitionModel:
    kw.setdefault("gamma", 0.9)
    kw.setdefault("weights", {"pain": 4.0, "painless": 0.0})
    return TransitionModel(("stay", "left", "right"), **kw)


def test_stochastic_rewards_count_by_their_mean_not_the_best_trajectory() -> None:
    """'right' once paid 20 but pays 2 on average; 'left' pays 5 every time: left is better."""
    m = model(gamma=0.0)
    for i in range(10):
        m.observe(0, "right", 1, [("task", 20.0)] if i == 0 else [])
        m.observe(0, "left", 2, [("task", 5.0)])
    assert m.reward(0, "right") == pytest.approx(2.0)
    assert m.q(0, "left") > m.q(0, "right")


def test_credit_goes_to_the_action_that_ran() -> None:
    m = model(gamma=0.0)
    m.observe(0, "left", 1, [("task", 10.0)])
    m.observe(0, "right", 1, [])
    assert m.reward(0, "left") == 10.0 and m.reward(0, "right") == 0.0
    assert m.visits(0, "left") == 1 and m.visits(0, "stay") == 0


def chain_model(rng: np.random.Generator, n: int = 12) -> TransitionModel:
    """A random stochastic chain-and-shortcut MDP observed in a random order."""
    m = model()
    for _ in range(600):
        c = int(rng.integers(n))
        a = str(rng.choice(["stay", "left", "right"]))
        nxt = {"stay": c, "left": max(c - 1, 0), "right": min(c + 1, n - 1)}[a]
        if rng.random() < 0.2:
            nxt = int(rng.integers(n))
        reward = [("task", 10.0)] if nxt == n - 1 and rng.random() < 0.5 else []
        if rng.random() < 0.1:
            reward.append(("pain", -0.5))
        m.observe(c, a, nxt, reward)
        m.sweep(5)
    return m


@pytest.mark.parametrize("seed", range(4))
def test_prioritised_sweeping_reaches_the_value_iteration_fixed_point(seed) -> None:
    m = chain_model(np.random.default_rng(seed))
    exact = m.value_iteration()
    assert m.pending() > 0, "a small budget leaves work queued"
    while m.pending():
        m.sweep(50)
    for c, v in exact.items():
        assert m.values[c] == pytest.approx(v, abs=1e-2)
    assert exact[11] > exact[0] > 0, "values grow towards the rewarded end"


def test_values_propagate_back_along_the_graph() -> None:
    m = model(gamma=0.5)
    m.observe(0, "right", 1, [])
    m.observe(1, "right", 2, [])
    m.observe(2, "stay", 2, [("task", 8.0)])
    while m.pending():
        m.sweep(10)
    assert m.values[2] == pytest.approx(16.0, abs=1e-3)  # 8 / (1 - 0.5)
    assert m.values[1] == pytest.approx(8.0, abs=1e-3)
    assert m.values[0] == pytest.approx(4.0, abs=1e-3)


def test_pain_is_below_the_cost_of_doing_nothing() -> None:
    """Experiment 11's flaw: a one-pain path (-0.5) beat doing nothing (-1). Here a pain counts
    pain_weight times (-2) and doing nothing is worth 0: staying put wins."""
    m = model()
    m.observe(0, "left", 1, [("pain", -0.5)])
    m.observe(0, "stay", 0, [])
    while m.pending():
        m.sweep(10)
    assert m.q(0, "left") == pytest.approx(-2.0 + 0.9 * m.values[1])
    assert m.q(0, "left") < -1.0 < m.q(0, "stay") == 0.0
    assert m.values[0] == 0.0


def test_reward_categories_are_weighted() -> None:
    """The painless +0.5 of every move is not the task: its category weighs 0."""
    m = model(gamma=0.0)
    m.observe(0, "left", 1, [("painless", 0.5)])
    m.observe(0, "right", 1, [("painless", 0.5), ("task", 10.0)])
    assert m.reward(0, "left") == 0.0
    assert m.reward(0, "right") == 10.0


def test_the_goal_is_the_best_rewarded_state_on_arrival() -> None:
    m = model()
    assert m.goal() is None
    m.observe(0, "left", 1, [])
    assert m.goal() is None, "no reward yet: no goal"
    m.observe(0, "right", 2, [("task", 10.0)])
    m.observe(0, "right", 2, [("task", 10.0)])
    m.observe(0, "left", 3, [("task", 10.0)])
    m.observe(1, "left", 3, [])
    assert m.goal() == 2, "arrival mean 10 over 2 visits beats 5 over 2"
    m.observe(6, "left", 7, [("task", 12.0)])
    assert m.goal() == 2, "rewarded twice beats rewarded once (a little more)"
    assert m.goal(pseudo_count=0.0) == 7
    m.observe(4, "left", 5, [("pain", -0.5)])
    assert m.goal() == 2


def test_arrival_reward_and_value_of_a_state() -> None:
    m = model(gamma=0.0)
    assert m.arrival(3) == 0.0 and m.value(3) == 0.0
    m.observe(0, "left", 3, [("task", 10.0)])
    m.observe(1, "right", 3, [])
    assert m.arrival(3) == pytest.approx(5.0)
    m.sweep(10)
    assert m.value(0) == pytest.approx(10.0) and m.value(1) == 0.0


def test_the_goal_among_some_states() -> None:
    m = model()
    m.observe(0, "left", 1, [("task", 10.0)])
    m.observe(0, "left", 2, [("task", 5.0)])
    assert m.goal() == 1 and m.goal(among={2, 3}) == 2 and m.goal(among={3}) is None
