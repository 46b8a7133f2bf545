"""The ``graph`` engine: a Decision Engine that learns from the episode graph.

Each tick (``engines.interval_seconds``) that its previous macro-action has had time to run, it

1. reads what the episode memory learnt since its previous tick, through the memory contract
   (``EpisodeMemory.chain_after``: the chain's States and Rewards since a point, and
   ``current_perceptions``), so ``--memory inproc`` and ``--memory neo4j`` give the same log;
2. turns every State of the chain into a merged state (:mod:`.states`) and every pair of States
   into a transition of the macro-action that ran between them, with the Rewards that arrived
   during it (credit to the macro-action that caused the change), per reward category
   (:mod:`.model`), and backs the values up over the graph by prioritised sweeping;
3. logs a ``StateCreated`` of the newest readings of its channels, and picks a macro-action:
   ε-greedy (ε decays to a floor, exploring with relative right-arm moves) over ``stay`` (look
   at the two stalest channels), ``move:<motor>:±`` (function_0007 by ±step) and ``approach``
   (thesis fig. 39's approximation actions: move the joints farthest from the best-rewarded
   merged state towards its centre); ``look`` (perceive every channel) follows a surprise,
   a reading the last macro-action cannot explain (the world moved the arm).

It perceives only through ``PerceptionRecorded`` readings and ``FeedbackGiven`` Rewards (never
the body), and draws randomness only from ``ctx.rng``.
"""

from __future__ import annotations

from typing import Any

from mhbp.actions.macro import direction_of
from mhbp.engines.base import EngineContext
from mhbp.engines.graph.config import GraphConfig
from mhbp.engines.graph.model import TransitionModel
from mhbp.engines.graph.states import StateClusters
from mhbp.engines.memory import Reward
from mhbp.errors import ConfigError
from recorders.events import Event, MacroActionCreated, MicroCall, StateCreated

CHAIN_PAGE = 1000
"""Chain rows read per memory call."""

STAY, APPROACH, LOOK = "stay", "approach", "look"

APPROACH_TOLERANCE = 0.1
"""An approximation action moves a joint farther than this many channel scales from the goal
state's centre (within the goal state too: its centre is where the reward was, its edge may not be)."""


def move_key(motor: str, sign: int) -> str:
    return f"move:{motor}:{'+' if sign > 0 else '-'}"


class GraphEngine:
    """See the module docstring."""

    name = "graph"
    Config = GraphConfig

    def __init__(self, ctx: EngineContext) -> None:
        if ctx.memory is None:
            raise ConfigError("the graph engine needs an episode memory (EngineContext.memory)")
        self.ctx = ctx
        self.memory = ctx.memory
        self.s: GraphConfig = ctx.settings if ctx.settings is not None else GraphConfig()
        self.motors = _motors(ctx, self.s)
        self.channels = (*self.motors, *(c for c in self.s.extra_channels if c not in self.motors))
        self.moves = tuple(move_key(m, sign) for m in self.motors for sign in (1, -1))
        self.clusters = StateClusters(self.channels, self.s.radius, self.s.scale_floor)
        weights = {"pain": self.s.pain_weight, "painless": self.s.painless_weight, "intrinsic": self.s.intrinsic_weight}
        self.model = TransitionModel((STAY, APPROACH, *self.moves), gamma=self.s.gamma, weights=weights,
                                     default_weight=self.s.other_weight)
        self.micro_ns = round(ctx.config.run.micro_action_seconds * 1e9)
        self.epsilon = self.s.epsilon_start
        self.decisions = 0
        # what it has perceived
        self.belief: dict[str, float] = {}
        self._reading: dict[str, tuple[int, int]] = {}
        """Channel → (t_ns, id) of the reading the belief holds."""
        self._seen: tuple[int, int] = (-1, -1)
        self._expect: dict[str, tuple[float, float]] | None = {}
        """Channel → the range its next reading should lie in after the last macro-action (None after a look)."""
        self._look_next = True
        # what it has done, and how far it has read the chain
        self._busy_until = -1
        self._last_action: int | None = None
        self._keys: dict[int, str] = {}
        """Its macro-action ids → action key."""
        self._state_cluster: dict[int, int] = {}
        self._chain_at: tuple[int, int] = (-1, -1)
        self._prev: tuple[int, int] | None = None
        """(State id, cluster) that the pending rewards follow."""
        self._pending: list[tuple[str, float]] = []

    # ------------------------------------------------------------------ the tick

    def tick(self, now_ns: int) -> list[Event]:
        if now_ns < self._busy_until:
            return []
        self._perceive()
        self._learn()
        self.model.sweep(self.s.sweep_budget)
        state_id = self.ctx.ids.next()
        state = StateCreated(
            t_ns=now_ns, state_id=state_id, perception_ids=self._support(), values=dict(sorted(self.belief.items())),
            action_ids=(self._last_action,) if self._last_action is not None else (),
        )
        cluster = self.clusters.assign(self.belief)
        self._state_cluster[state_id] = cluster
        key = self._choose(cluster)
        calls = self._calls(key)
        action_id = self.ctx.ids.next()
        self._keys[action_id] = key
        self._last_action = action_id
        self._busy_until = now_ns + len(calls) * self.micro_ns
        self.decisions += 1
        self.epsilon = max(self.s.epsilon_floor, self.epsilon * self.s.epsilon_decay)
        action = MacroActionCreated(t_ns=now_ns, action_id=action_id, engine=self.name, calls=calls,
                                    direction=direction_of(calls))
        return [state, action]

    # ------------------------------------------------------------------ reading the memory

    def _perceive(self) -> None:
        """Take the readings of its channels since its previous tick; a reading its last
        macro-action cannot explain makes the next one a look."""
        window = self.ctx.config.decision.state_perceptions
        fresh = [r for r in self.memory.current_perceptions(window) if (r.t_ns, r.id) > self._seen]
        for reading in reversed(fresh):  # oldest first
            key = (reading.t_ns, reading.id)
            self._seen = max(self._seen, key)
            name = reading.name
            if name not in self.clusters.channels:
                continue
            value = reading.value
            if self._expect is not None:  # None: it looked, any reading is news, none a surprise
                lo, hi = self._expect.get(name, (self.belief.get(name, value), self.belief.get(name, value)))
                if value < lo - self.s.surprise or value > hi + self.s.surprise:
                    self._look_next = True
            self.belief[name] = value
            self._reading[name] = key
        if any(m not in self.belief for m in self.motors):
            self._look_next = True
        self._expect = {}

    def _learn(self) -> None:
        """Every State and Reward of the chain since the last read becomes part of the model."""
        while True:
            rows = self.memory.chain_after(self._chain_at[0], self._chain_at[1], CHAIN_PAGE)
            for row in rows:
                self._chain_at = (row.t_ns, row.id)
                if isinstance(row, Reward):
                    self._pending.append((row.source, row.value))
                    continue
                sid = row.id
                cluster = self._state_cluster.get(sid)
                if cluster is None:  # a State this engine did not make: not one of its transitions
                    self._prev, self._pending = None, []
                    continue
                actions = [self._keys[a] for a in row.action_ids if a in self._keys]
                if self._prev is not None and len(actions) == 1:
                    self.model.observe(self._prev[1], actions[0], cluster, self._pending)
                self._prev, self._pending = (sid, cluster), []
            if len(rows) < CHAIN_PAGE:
                return

    def _support(self) -> tuple[int, ...]:
        """The readings the State is made of, newest first."""
        return tuple(i for _, i in sorted(self._reading.values(), reverse=True))

    # ------------------------------------------------------------------ choosing

    def _choose(self, cluster: int) -> str:
        if self._look_next:
            self._look_next = False
            return LOOK
        rng = self.ctx.rng
        if rng.random() < self.epsilon:
            return self.moves[int(rng.integers(len(self.moves)))]
        allowed = [STAY, *self.moves]
        if self._goal() is not None:
            allowed.append(APPROACH)
        values = [self._estimate(cluster, a) for a in allowed]
        best = max(values)
        tied = [a for a, v in zip(allowed, values) if v >= best - 1e-9]
        return tied[int(rng.integers(len(tied)))] if len(tied) > 1 else tied[0]

    def _estimate(self, cluster: int, key: str) -> float:
        """Q of ``key`` here: what it did here (``visits`` times), shrunk towards what it should
        do (the merged state its moves lead to in perception space: arrival reward + γ·V) by
        ``prediction_weight``; never tried here, the prediction alone, which carries what was
        learnt in one state to states never seen."""
        predicted = dict(self.belief)
        for motor, delta in self._deltas(key):
            predicted[motor] = predicted[motor] + delta
        n = self.model.visits(cluster, key)
        after = self.clusters.nearest(predicted) if key != STAY else cluster
        if after is None:  # it leads somewhere never seen: only what it did here counts
            return self.model.q(cluster, key) if n else self.model.untried
        guess = self.model.arrival(after) + self.model.gamma * self.model.value(after)
        k = self.s.prediction_weight
        return (n * self.model.q(cluster, key) + k * guess) / (n + k) if n + k > 0 else guess

    # ------------------------------------------------------------------ macro-actions

    def _deltas(self, key: str) -> list[tuple[str, float]]:
        """The relative moves of macro-action ``key`` (none for ``stay`` and ``look``)."""
        if key.startswith("move:"):
            _, motor, sign = key.split(":")
            return [(motor, self.s.step if sign == "+" else -self.s.step)]
        if key == APPROACH:
            return self._approach()
        return []

    def _calls(self, key: str) -> tuple[MicroCall, ...]:
        if key == LOOK:  # it looks because it does not know: any reading is welcome
            self._expect = None
            return tuple(MicroCall("function_0005", {"motor": m}) for m in self.motors)
        calls = [self._move(motor, delta) for motor, delta in self._deltas(key)]
        while len(calls) < 2:
            moved = tuple(c.params["motor"] for c in calls)
            calls.append(self._read(self._stalest(1, exclude=moved)[0]))
        return tuple(calls)

    def _goal(self) -> int | None:
        """The best-rewarded merged state among those that agree with the current readings of the
        channels it does not move (e.g. a reach target): where to approach now."""
        fixed = [i for i, c in enumerate(self.clusters.channels) if c not in self.motors and c in self.belief]
        if not fixed:
            return self.model.goal(self.s.goal_pseudo_count)
        near = self.clusters.agreeing(self.belief, fixed)
        return self.model.goal(self.s.goal_pseudo_count, among=near)

    def _approach(self) -> list[tuple[str, float]]:
        """Approximation moves: the joints farthest (in channel scales) from the goal state's centre,
        at most ``approach_step`` each towards it."""
        goal = self._goal()
        if goal is None:
            return []
        centre = self.clusters.centre(goal)
        scales = self.clusters.scales.scales()
        gaps = []
        for i, motor in enumerate(self.clusters.channels):
            if motor not in self.motors or motor not in self.belief or centre[i] != centre[i]:
                continue
            gap = float(centre[i]) - self.belief[motor]
            if abs(gap) / scales[i] > APPROACH_TOLERANCE:
                gaps.append((-abs(gap) / scales[i], i, motor, gap))
        gaps.sort()
        limit = self.s.approach_step
        return [(motor, max(-limit, min(limit, gap))) for _, _, motor, gap in gaps[: self.s.approach_joints]]

    def _read(self, motor: str) -> MicroCall:
        at = self.belief.get(motor)
        if at is not None and self._expect is not None:
            self._expect[motor] = (at, at)
        return MicroCall("function_0005", {"motor": motor})

    def _move(self, motor: str, delta: float) -> MicroCall:
        at = self.belief.get(motor)
        if at is not None and self._expect is not None:
            self._expect[motor] = (min(at, at + delta), max(at, at + delta))
        return MicroCall("function_0007", {"motor": motor, "delta": float(delta)})

    def _stalest(self, n: int, exclude: tuple[str, ...] = ()) -> list[str]:
        """The ``n`` motors whose reading is oldest (never read first), in motor order among equals."""
        order = sorted((self._reading.get(m, (-1, -1)), i, m) for i, m in enumerate(self.motors) if m not in exclude)
        return [m for _, _, m in order[:n]] or list(self.motors[:n])

    # ------------------------------------------------------------------ for people and tests

    def summary(self) -> dict[str, Any]:
        return {"clusters": len(self.clusters), "decisions": self.decisions, "epsilon": self.epsilon,
                "goal": self.model.goal(self.s.goal_pseudo_count)}


def _motors(ctx: EngineContext, s: GraphConfig) -> tuple[str, ...]:
    """The motors it moves and reads: ``channels``, else ``out_motors`` ∩ ``in_motors``, else every motor."""
    m = ctx.config.micro_actions
    known = list(ctx.body.motors)
    if s.channels:
        wanted = list(s.channels)
    elif m.out_motors:
        wanted = [x for x in m.out_motors if not m.in_motors or x in m.in_motors]
    else:
        wanted = known
    unknown = [x for x in wanted if x not in known]
    if unknown:
        raise ConfigError(f"[engines.graph] channels: {', '.join(unknown)} is not a motor of the body",
                          hint=f"use motor names such as {', '.join(known[:3])}")
    if not wanted:
        raise ConfigError("[engines.graph] has no motor to move and perceive",
                          hint="set [engines.graph] channels or micro_actions.out_motors")
    return tuple(wanted)
