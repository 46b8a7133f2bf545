"""The ``mfec`` engine: model-free episodic control (Blundell et al. 2016) on the right arm.

Per context (what the task perceives, :mod:`.arm`) and action a buffer of (state, best return
seen), the state being the perceived positions of ``[engines.mfec] joints`` (all six of the right
arm by default) normalised by their ranges to [0, 1]. ``Q(s, a)`` is the stored value
when ``s`` is in ``a``'s buffer (within ``match_tolerance``), else the mean over its ``k``
nearest states (Euclidean); an action with an empty buffer is tried first. The return of a
decision is the discounted sum of the rewards of the ``horizon`` decisions from it on (a finite
horizon), cut short when the body is perceived to have been moved from outside (an episode's
reset): the decision during which that happened is dropped, its state may have been stale.
ε-greedy with ε decaying by simulation time. Buffers hold at most ``capacity`` states per action
(the oldest goes first).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mhbp.config.fields import ranged
from mhbp.engines.base import EngineContext
from mhbp.engines.learners.arm import RIGHT_ARM, ArmLearner, epsilon_greedy, normalised


@dataclass(frozen=True)
class MfecConfig:
    """``[engines.mfec]``."""

    joints: tuple[str, ...] = RIGHT_ARM
    """The joints the learner moves and perceives (its state and its actions); the level field's
    default: all six. (``mfec-tuned`` keeps the hand-picked ``RIGHT_ARM[:4]``.)"""
    delta: float = ranged(0.6, 0.0, 3.14, low_open=True)
    """Radians of one relative move."""
    look: bool = True
    """Each decision also reads one other joint of the state (round robin), to notice a reset sooner."""
    k: int = ranged(5, 1, 1000)
    """Neighbours averaged for a state not in the buffer."""
    gamma: float = ranged(0.95, 0.0, 1.0)
    """Discount per decision."""
    horizon: int = ranged(40, 1, 100_000)
    """Decisions whose rewards make one return."""
    capacity: int = ranged(20_000, 1, 10_000_000)
    """States kept per action."""
    match_tolerance: float = ranged(1e-6, 0.0, 1.0)
    """Normalised distance within which two states are the same."""
    epsilon_start: float = ranged(0.3, 0.0, 1.0)
    """Chance of a random action at t = 0."""
    epsilon_end: float = ranged(0.02, 0.0, 1.0)
    """The chance of a random action it decays towards (it never stops exploring entirely)."""
    epsilon_half_life_seconds: float = ranged(300.0, 0.0, 1e7)
    """Simulated seconds in which ε halves its distance to ``epsilon_end`` (0 = always ``epsilon_end``)."""


class EpisodicBuffer:
    """One action's (state, best return) pairs with kNN estimates (pure logic)."""

    def __init__(self, dims: int, capacity: int) -> None:
        self.keys = np.empty((0, dims))
        self.returns = np.empty(0)
        self.capacity = capacity

    def __len__(self) -> int:
        return len(self.returns)

    def estimate(self, state: np.ndarray, k: int, tolerance: float) -> float:
        """The stored return of ``state`` if held, else the mean of the ``k`` nearest (+inf when empty)."""
        if not len(self):
            return float("inf")
        dist = np.sqrt(((self.keys - state) ** 2).sum(axis=1))
        nearest = np.argsort(dist, kind="stable")[:k]
        if dist[nearest[0]] <= tolerance:
            return float(self.returns[nearest[0]])
        return float(self.returns[nearest].mean())

    def write(self, state: np.ndarray, value: float, tolerance: float) -> None:
        """Keep the best return seen for ``state`` (a new entry unless held within ``tolerance``)."""
        if len(self):
            dist = np.sqrt(((self.keys - state) ** 2).sum(axis=1))
            i = int(np.argmin(dist))
            if dist[i] <= tolerance:
                self.returns[i] = max(self.returns[i], value)
                return
        self.keys = np.vstack([self.keys, state[None, :]])[-self.capacity:]
        self.returns = np.append(self.returns, value)[-self.capacity:]


@dataclass
class _Open:
    """A decision whose return is still being summed."""

    state: np.ndarray
    action: int
    context: int = 0
    total: float = 0.0
    weight: float = 1.0
    steps: int = 0


class MfecEngine(ArmLearner):
    """Model-free episodic control on the right arm (see the module doc)."""

    name = "mfec"
    Config = MfecConfig

    def __init__(self, ctx: EngineContext) -> None:
        super().__init__(ctx)
        self._buffers: dict[int, list[EpisodicBuffer]] = {}
        self._open: list[_Open] = []

    def buffers_of(self, context: int) -> list[EpisodicBuffer]:
        """The per-action buffers of one context (made empty when first needed)."""
        buffers = self._buffers.get(context)
        if buffers is None:
            buffers = self._buffers[context] = [EpisodicBuffer(len(self.joints), self.settings.capacity) for _ in self.moves]
        return buffers

    @property
    def buffers(self) -> list[EpisodicBuffer]:
        """The current context's per-action buffers."""
        return self.buffers_of(self.context)

    def estimates(self, state: np.ndarray) -> np.ndarray:
        """Q of every action at believed positions ``state`` (radians)."""
        s: MfecConfig = self.settings
        key = normalised(state, self.senses.low, self.senses.high)
        return np.array([b.estimate(key, s.k, s.match_tolerance) for b in self.buffers])

    def decide(self, state: np.ndarray, epsilon: float) -> int:
        choice = epsilon_greedy(self.estimates(state), epsilon, self.ctx.rng)
        self._open.append(_Open(normalised(state, self.senses.low, self.senses.high), choice, self.context))
        return choice

    def learn(self, reward: float, state: np.ndarray | None, surprised: bool) -> None:
        s: MfecConfig = self.settings
        if surprised:
            if self._open and self.decided_last:
                self._open.pop()  # decided on a state the reset may have made stale
            for item in self._open:
                self._close(item)
            self._open.clear()
            return
        still = []
        for item in self._open:
            item.total += item.weight * reward
            item.weight *= s.gamma
            item.steps += 1
            if item.steps >= s.horizon:
                self._close(item)
            else:
                still.append(item)
        self._open = still

    def _close(self, item: _Open) -> None:
        self.buffers_of(item.context)[item.action].write(item.state, item.total, self.settings.match_tolerance)

