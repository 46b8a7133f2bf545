"""The ``qtable`` engine: tabular Q-learning over the binned right-arm joint positions it perceives.

State: the context (what the task perceives, :mod:`.arm`) and each joint of ``[engines.qtable]
joints`` (all six of the right arm by default) as perceived, binned into ``bins`` equal parts of
its range (the same number for every joint by default). Actions: ``stay`` and ±``delta`` on each joint (:func:`.arm.action_set`). Reward: the
sum of every ``FeedbackGiven`` value since the previous decision. After each decision's
outcome is perceived, ``Q(s, a) += alpha * (r + gamma * max Q(s', ·) - Q(s, a))``; a transition
during which the body was moved from outside (an episode's reset, perceived as a surprise) is
not learnt from. ε-greedy with ε decaying by simulation time (:func:`.arm.epsilon_at`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mhbp.config.fields import ranged
from mhbp.engines.base import EngineContext
from mhbp.engines.learners.arm import RIGHT_ARM, ArmLearner, epsilon_greedy
from mhbp.errors import ConfigError


@dataclass(frozen=True)
class QTableConfig:
    """``[engines.qtable]``."""

    joints: tuple[str, ...] = RIGHT_ARM
    """The joints the learner moves and perceives (its actions); the level field's default: all six."""
    bins: tuple[int, ...] = (3, 3, 3, 3, 3, 3)
    """Bins of each joint's range, in ``joints`` order (1 = the joint is left out of the state, and
    not perceived again after a reset); the level field's default: the same for every joint.
    (``qtable-tuned`` keeps the hand-picked ``joints = RIGHT_ARM[:4]``, ``bins = (1, 6, 1, 4)``.)"""
    delta: float = ranged(0.6, 0.0, 3.14, low_open=True)
    """Radians of one relative move."""
    look: bool = True
    """Each decision also reads one other joint of the state (round robin), to notice a reset sooner."""
    alpha: float = ranged(0.3, 0.0, 1.0, low_open=True)
    """Learning rate."""
    gamma: float = ranged(0.9, 0.0, 0.999)
    """Discount per decision."""
    q_init: float = ranged(10.0, -1_000.0, 1_000.0)
    """Value of an action never tried: above what a steady +0.5 painless reward is worth
    (0.5 / (1 - gamma) = 5), so that reward alone never stops the learner trying the other actions."""
    epsilon_start: float = ranged(0.3, 0.0, 1.0)
    """Chance of a random action at t = 0."""
    epsilon_end: float = ranged(0.02, 0.0, 1.0)
    """The chance of a random action it decays towards (it never stops exploring entirely)."""
    epsilon_half_life_seconds: float = ranged(120.0, 0.0, 1e7)
    """Simulated seconds in which ε halves its distance to ``epsilon_end`` (0 = always ``epsilon_end``)."""


class QTable:
    """Q-values of binned states (pure logic: no body, no events)."""

    def __init__(self, low: np.ndarray, high: np.ndarray, bins: tuple[int, ...], actions: int, q_init: float) -> None:
        self.low, self.high = np.asarray(low, float), np.asarray(high, float)
        self.bins = np.asarray(bins, dtype=np.int64)
        self.actions = actions
        self.q_init = q_init
        self._q: dict[tuple[int, ...], np.ndarray] = {}

    def key(self, state: np.ndarray) -> tuple[int, ...]:
        """The bin of each joint (an index in ``0 .. bins-1``; the range's ends belong to the end bins)."""
        share = (np.asarray(state, float) - self.low) / (self.high - self.low)
        index = np.floor(share * self.bins).astype(np.int64)
        return tuple(int(i) for i in np.clip(index, 0, self.bins - 1))

    def values(self, key: tuple[int, ...]) -> np.ndarray:
        """Q of every action in state ``key`` (created at ``q_init``)."""
        q = self._q.get(key)
        if q is None:
            q = self._q[key] = np.full(self.actions, self.q_init, dtype=float)
        return q

    def update(self, key: tuple[int, ...], action: int, reward: float, next_key: tuple[int, ...],
               alpha: float, gamma: float) -> float:
        """One Q-learning step; returns the TD error."""
        q = self.values(key)
        error = reward + gamma * float(self.values(next_key).max()) - float(q[action])
        q[action] += alpha * error
        return error

    def __len__(self) -> int:
        return len(self._q)


class QTableEngine(ArmLearner):
    """Tabular Q-learning on the right arm (see the module doc)."""

    name = "qtable"
    Config = QTableConfig

    def __init__(self, ctx: EngineContext) -> None:
        s: QTableConfig = ctx.settings if ctx.settings is not None else QTableConfig()
        if len(s.bins) != len(s.joints) or any(b < 1 for b in s.bins):
            raise ConfigError(f"[engines.qtable] bins must give one count >= 1 per joint ({len(s.joints)} joints), "
                              f"got {list(s.bins)}")
        super().__init__(ctx)
        self.table = QTable(self.senses.low, self.senses.high, s.bins, len(self.moves), s.q_init)
        self._last: tuple[tuple[int, ...], int] | None = None

    def state_mask(self) -> np.ndarray:
        """A joint with one bin is not in the state: its reading is never needed."""
        return np.asarray(self.settings.bins) > 1

    def decide(self, state: np.ndarray, epsilon: float) -> int:
        key = (self.context, *self.table.key(state))
        choice = epsilon_greedy(self.table.values(key), epsilon, self.ctx.rng)
        self._last = (key, choice)
        return choice

    def learn(self, reward: float, state: np.ndarray | None, surprised: bool) -> None:
        last, self._last = self._last, None
        if last is None or surprised or state is None:
            return
        s: QTableConfig = self.settings
        self.table.update(last[0], last[1], reward, (self.context, *self.table.key(state)), s.alpha, s.gamma)
