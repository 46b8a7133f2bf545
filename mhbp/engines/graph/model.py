"""The merged-state transition model and its values, backed up by prioritised sweeping.

Every transition is ``(cluster, action) → cluster'`` with the rewards that arrived between the two
States, kept per reward category (the Reward's ``source``: ``task``, ``tutor``, ``pain``,
``painless``, ``intrinsic`` …; thesis ch. 5, "categorization of rewards"). A category's weight
turns its mean into value, so a stochastic reward counts by its mean, never by the best single
trajectory:

    Q(c, a) = Σ_k w_k · mean_k(c, a) + γ · Σ_c' P(c' | c, a) · V(c')
    V(c)    = max over the allowed actions a of Q(c, a), an action never tried there worth ``untried``

Prioritised sweeping (Moore & Atkeson 1993) keeps V up to date: a changed cluster's predecessors
are queued by how much the change can move them, and each call of :meth:`sweep` backs up at most
``budget`` clusters, the largest change first (ties by cluster id, so it is deterministic).
:meth:`value_iteration` computes the fixed point exactly (for tests and for checking a sweep).
"""

from __future__ import annotations

import heapq
from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

Action = str


@dataclass
class _Edge:
    """What is known of one (cluster, action): visits, reward sums per category, successors."""

    visits: int = 0
    rewards: dict[str, float] = field(default_factory=dict)
    successors: dict[int, int] = field(default_factory=dict)


class TransitionModel:
    """Counts, mean rewards and values over merged states (see the module docstring)."""

    def __init__(self, actions: Iterable[Action], *, gamma: float, weights: Mapping[str, float],
                 default_weight: float = 1.0, untried: float = 0.0, tolerance: float = 1e-4) -> None:
        self.actions = tuple(actions)
        self.gamma = float(gamma)
        self.weights = dict(weights)
        self.default_weight = float(default_weight)
        self.untried = float(untried)
        self.tolerance = float(tolerance)
        self._edges: dict[tuple[int, Action], _Edge] = {}
        self._tried: dict[int, list[Action]] = defaultdict(list)
        self._predecessors: dict[int, set[tuple[int, Action]]] = defaultdict(set)
        self._entered: dict[int, list[float]] = {}
        """Per cluster: [weighted reward sum, count] of the transitions that ended in it."""
        self.values: dict[int, float] = {}
        self._queue: list[tuple[float, int]] = []

    # ------------------------------------------------------------------ learning

    def observe(self, cluster: int, action: Action, after: int, rewards: Iterable[tuple[str, float]]) -> None:
        """One transition and the rewards (``(category, value)``) that arrived during it."""
        edge = self._edges.get((cluster, action))
        if edge is None:
            edge = self._edges[(cluster, action)] = _Edge()
            self._tried[cluster].append(action)
        edge.visits += 1
        total = 0.0
        for category, value in rewards:
            edge.rewards[category] = edge.rewards.get(category, 0.0) + float(value)
            total += self.weight(category) * float(value)
        edge.successors[after] = edge.successors.get(after, 0) + 1
        self._predecessors[after].add((cluster, action))
        entered = self._entered.setdefault(after, [0.0, 0])
        entered[0] += total
        entered[1] += 1
        self.values.setdefault(after, self.untried)
        self._push(cluster, float("inf"))

    def weight(self, category: str) -> float:
        return self.weights.get(category, self.default_weight)

    # ------------------------------------------------------------------ values

    def reward(self, cluster: int, action: Action) -> float:
        """Weighted mean reward of ``action`` in ``cluster`` (0 when never tried)."""
        edge = self._edges.get((cluster, action))
        if edge is None or not edge.visits:
            return 0.0
        return sum(self.weight(k) * v for k, v in edge.rewards.items()) / edge.visits

    def q(self, cluster: int, action: Action) -> float:
        """Q(c, a); ``untried`` for an action never taken in ``cluster``."""
        edge = self._edges.get((cluster, action))
        if edge is None:
            return self.untried
        future = sum(n * self.values.get(c, self.untried) for c, n in edge.successors.items()) / edge.visits
        return self.reward(cluster, action) + self.gamma * future

    def value(self, cluster: int) -> float:
        """V(c) as backed up so far (``untried`` for a state it never left)."""
        return self.values.get(cluster, self.untried)

    def arrival(self, cluster: int) -> float:
        """Weighted mean reward of the transitions that ended in ``cluster`` (0 if none)."""
        total, count = self._entered.get(cluster, (0.0, 0))
        return total / count if count else 0.0

    def visits(self, cluster: int, action: Action) -> int:
        edge = self._edges.get((cluster, action))
        return edge.visits if edge is not None else 0

    def backup(self, cluster: int, allowed: Iterable[Action] | None = None) -> float:
        """V(c) from its Q values (``allowed`` defaults to every action)."""
        acts = self.actions if allowed is None else tuple(allowed)
        tried = set(self._tried.get(cluster, ()))
        best = None
        for a in acts:
            value = self.q(cluster, a) if a in tried else self.untried
            if best is None or value > best:
                best = value
        return self.untried if best is None else best

    def sweep(self, budget: int) -> int:
        """Back up at most ``budget`` queued clusters, largest priority first; returns how many."""
        done = 0
        while self._queue and done < budget:
            _, cluster = heapq.heappop(self._queue)
            done += 1
            old = self.values.get(cluster, self.untried)
            new = self.backup(cluster)
            self.values[cluster] = new
            change = abs(new - old)
            if change <= self.tolerance:
                continue
            for pred, action in sorted(self._predecessors.get(cluster, ())):
                edge = self._edges[(pred, action)]
                self._push(pred, self.gamma * change * edge.successors[cluster] / edge.visits)
        return done

    def value_iteration(self, tolerance: float = 1e-9, max_sweeps: int = 10_000) -> dict[int, float]:
        """The exact fixed point of V (Gauss-Seidel sweeps in cluster order), without changing the model."""
        keep = dict(self.values)
        clusters = sorted(set(self.values) | set(self._tried))
        try:
            for _ in range(max_sweeps):
                delta = 0.0
                for c in clusters:
                    new = self.backup(c)
                    delta = max(delta, abs(new - self.values.get(c, self.untried)))
                    self.values[c] = new
                if delta <= tolerance:
                    break
            return dict(self.values)
        finally:
            self.values = keep

    def pending(self) -> int:
        return len(self._queue)

    def _push(self, cluster: int, priority: float) -> None:
        if priority > self.tolerance:
            heapq.heappush(self._queue, (-priority, cluster))

    # ------------------------------------------------------------------ goals

    def goal(self, pseudo_count: float = 2.0, among: set[int] | None = None) -> int | None:
        """The cluster with the best weighted mean reward on arrival, if that is above 0 (ties: lowest
        id) among ``among`` (default: all); the mean counts ``pseudo_count`` unrewarded arrivals more,
        so a state rewarded often is preferred to one rewarded once."""
        best, best_value = None, 0.0
        for cluster in sorted(self._entered):
            if among is not None and cluster not in among:
                continue
            total, count = self._entered[cluster]
            mean = total / (count + pseudo_count)
            if mean > best_value:
                best, best_value = cluster, mean
        return best

    def clusters(self) -> int:
        return len(set(self.values) | set(self._tried))
