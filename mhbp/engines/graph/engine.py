"""The ``graph`` engine: a Decision Engine that learns from the episode graph where the rewards
are, for each goal the world names, and goes there.

Each tick (``engines.interval_seconds``) that its previous macro-action has had time to run, it

1. takes the readings logged since its previous tick (:mod:`.feed`, through the memory contract,
   so ``--memory inproc`` and ``--memory neo4j`` give the same log): its motors' readings, and
   the readings of its context channels (what the world tells it and it does not move: the reach
   task's target). A motor reading its last macro-action cannot explain, or any fresh context
   reading, means the world moved the arm (an episode's reset): every motor reading is then
   stale until perceived again;
2. reads the chain's new States and Rewards (:mod:`.feed`) and learns from each transition
   between two of its own States that the world did not interrupt: the merged-state transition
   model with the rewards per category (:mod:`.model`, :mod:`.states`), and the goal points per
   context (:mod:`.goals`): each State it made is an arrival at its exact motor readings, and
   each weighted Reward is credited to where the arm was when it came (the running
   macro-action's start plus the moves it had made by then). A reset puts every point of the
   context back in favour;
3. logs a ``StateCreated`` of its fresh readings and picks one macro-action:

   - motors stale: *recover* — the fresh motors that are off the context's goal point move back
     first, then the stale motors are perceived, the ones whose reading after a reset is usually
     farthest from the goal first (:mod:`.attention`); without a goal, *look* at every stale motor;
   - the context has no goal (in favour): *jump* — move ``jump_joints`` motors to uniform positions
     up to ``jump_reach`` from where they are, or, with probability ``jump_near``, around the best
     point this context ever had, else (through the perceived goal) around the goal of the nearest
     other context (:mod:`.explore`), so every check sees the arm somewhere new;
   - otherwise ε-greedy: with probability ε (decaying to a floor, never 0) a relative move of one
     motor by ±``step``, the one least tried from this merged state (curiosity); else *approach*
     the goal point (thesis fig. 39's approximation actions: every motor off the point moves
     onto it, the farthest first), or, at the goal point, *stay* (perceive the motor of highest
     priority and the stalest other, which is how a reset is noticed half a second after it).

It perceives only through ``PerceptionRecorded`` readings and ``FeedbackGiven`` Rewards; from the
body it reads only its motors' declared ranges (as ``qtable`` and ``mfec`` do); it draws
randomness only from ``ctx.rng``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mhbp.actions.macro import direction_of
from mhbp.engines.base import EngineContext
from mhbp.engines.graph.attention import Priorities
from mhbp.engines.graph.config import GraphConfig
from mhbp.engines.graph.explore import jump
from mhbp.engines.graph.feed import MemoryFeed, Reading
from mhbp.engines.graph.goals import NO_CONTEXT, Contexts, GoalPoints
from mhbp.engines.graph.model import TransitionModel
from mhbp.engines.graph.states import StateClusters
from mhbp.engines.memory import Reward
from mhbp.errors import ConfigError
from recorders.events import Event, MacroActionCreated, MicroCall, StateCreated

STAY, APPROACH, JUMP, LOOK, RECOVER = "stay", "approach", "jump", "look", "recover"


def move_key(motor: str, sign: int) -> str:
    return f"move:{motor}:{'+' if sign > 0 else '-'}"


@dataclass(frozen=True)
class _Plan:
    """One of its macro-actions: when it started, from where, and its moves by call."""

    start_ns: int
    context: int
    start: np.ndarray | None
    """Its motors' readings when it started (None while a motor reading was stale)."""
    since_ns: int
    """The time of the oldest of those readings."""
    moves: tuple[tuple[int, int, float], ...]
    """(call index, motor index, delta) of each move."""


@dataclass(frozen=True)
class _Made:
    """What the engine knew when it made one of its States."""

    context: int
    cluster: int | None
    """Its merged state (None while a motor reading was stale)."""
    vector: np.ndarray | None
    """Its motors' readings (None while a motor reading was stale)."""
    interrupted: bool
    """The world moved the arm during the transition into it."""


class GraphEngine:
    """See the module docstring."""

    name = "graph"
    Config = GraphConfig

    def __init__(self, ctx: EngineContext) -> None:
        if ctx.memory is None:
            raise ConfigError("the graph engine needs an episode memory (EngineContext.memory)")
        self.ctx = ctx
        self.s: GraphConfig = ctx.settings if ctx.settings is not None else GraphConfig()
        self.motors = _motors(ctx, self.s)
        self._motor_set = frozenset(self.motors)
        self._body_motors = frozenset(ctx.body.motors)
        self.ranges = {m: (float(ctx.body.ranges[m][0]), float(ctx.body.ranges[m][1])) for m in self.motors}
        self.feed = MemoryFeed(ctx.memory, ctx.config.decision.state_perceptions)
        self.moves = tuple(move_key(m, sign) for m in self.motors for sign in (1, -1))
        self.clusters = StateClusters(self.motors, self.s.radius, self.s.scale_floor)
        self.contexts = Contexts(self.s.context_tolerance)
        self.goals = GoalPoints(self.s.goal_pseudo_count, self.s.goal_patience)
        self.priorities = Priorities(self.motors)
        self._weights = {"pain": self.s.pain_weight, "painless": self.s.painless_weight,
                         "intrinsic": self.s.intrinsic_weight}
        self.models: dict[int, TransitionModel] = {}
        self.micro_ns = round(ctx.config.run.micro_action_seconds * 1e9)
        self.epsilon = self.s.epsilon_start
        self.decisions = 0
        self.counts: dict[str, int] = {}
        """Macro-actions made, by kind (for people and tests)."""
        # what it perceives
        self.belief: dict[str, float] = {}
        self.fresh: set[str] = set()
        """Motors perceived since the world last moved the arm."""
        self._reading: dict[str, tuple[int, int]] = {}
        """Channel → (t_ns, id) of the reading the belief holds."""
        self.context_values: dict[str, float] = {}
        self.context = NO_CONTEXT
        self._expect: dict[str, tuple[float, float]] = {}
        """Fresh motor → the range its next reading should lie in after the last macro-action."""
        self._read_in_macro: set[str] = set()
        # what it has done, and what it learns from
        self._busy_until = -1
        self._last_action: int | None = None
        self._keys: dict[int, str] = {}
        """Its macro-action ids → action key."""
        self._made: dict[int, _Made] = {}
        self._prev: _Made | None = None
        self._pending: list[tuple[str, float]] = []
        self._plans: list[_Plan] = []
        """Its macro-actions not yet older than every reward still to be read, oldest first."""
        self._moves_of_world: list[tuple[int, int]] = []
        """(earliest, latest) time of each time the world moved the arm (a reset) that it noticed."""
        self._confirmed_ns = -1
        """The time of the latest motor reading that matched its expectation."""

    # ------------------------------------------------------------------ the tick

    def tick(self, now_ns: int) -> list[Event]:
        if now_ns < self._busy_until:
            return []
        interrupted = self._perceive()
        self._learn()
        model = self._model(self.context)
        model.sweep(self.s.sweep_budget)
        full = len(self.fresh) == len(self.motors)
        vector = np.array([self.belief[m] for m in self.motors]) if full else None
        cluster = self.clusters.assign(self.belief) if full else None
        state_id = self.ctx.ids.next()
        shown = {m: self.belief[m] for m in self.motors if m in self.fresh} | self.context_values
        state = StateCreated(
            t_ns=now_ns, state_id=state_id, perception_ids=self._support(shown), values=dict(sorted(shown.items())),
            action_ids=(self._last_action,) if self._last_action is not None else (),
        )
        self._made[state_id] = _Made(self.context, cluster, vector, interrupted)
        key, calls = self._choose(cluster)
        since = min((self._reading[m][0] for m in self.motors if m in self._reading), default=now_ns)
        self._plans.append(_Plan(now_ns, self.context, vector, since, tuple(
            (i, self.motors.index(c.params["motor"]), float(c.params["delta"]))
            for i, c in enumerate(calls) if c.function == "function_0007")))
        action_id = self.ctx.ids.next()
        self._keys[action_id] = key
        self._last_action = action_id
        self._busy_until = now_ns + len(calls) * self.micro_ns
        self.decisions += 1
        self.counts[key if not key.startswith("move:") else "move"] = self.counts.get(key if not key.startswith("move:") else "move", 0) + 1
        action = MacroActionCreated(t_ns=now_ns, action_id=action_id, engine=self.name, calls=calls,
                                    direction=direction_of(calls))
        return [state, action]

    # ------------------------------------------------------------------ perceiving

    def _is_context(self, name: str) -> bool:
        if self.s.context_channels:
            return name in self.s.context_channels
        return name not in self._body_motors

    def _perceive(self) -> bool:
        """Take the readings since the previous tick; True when the world moved the arm meanwhile."""
        interrupted = False
        goal = self.goals.goal(self.context)
        for r in self.feed.readings():
            if r.name in self._motor_set:
                if self._surprising(r):
                    interrupted = True
                    self._moves_of_world.append((self._confirmed_ns + 1, r.t_ns))
                    self._stale()
                elif r.name in self._expect:
                    self._confirmed_ns = r.t_ns
                if r.name not in self.fresh and r.name in self._read_in_macro and goal is not None:
                    self.priorities.observe(r.name, r.value - goal[self.motors.index(r.name)])
                self.belief[r.name] = r.value
                self.fresh.add(r.name)
                self._reading[r.name] = (r.t_ns, r.id)
            elif self._is_context(r.name):
                interrupted = True
                self._moves_of_world.append((r.t_ns, r.t_ns))
                self._stale()
                self.context_values[r.name] = r.value
                self._reading[r.name] = (r.t_ns, r.id)
                self.context = self.contexts.id_of([self.context_values[n] for n in sorted(self.context_values)])
                goal = self.goals.goal(self.context)
        self._expect = {}
        if interrupted:
            self.goals.forgive(self.context)
        return interrupted

    def _surprising(self, r: Reading) -> bool:
        expected = self._expect.get(r.name)
        if expected is None or r.name not in self.fresh:
            return False
        lo, hi = expected
        return r.value < lo - self.s.surprise or r.value > hi + self.s.surprise

    def _stale(self) -> None:
        self.fresh.clear()
        self._expect = {}

    def _support(self, shown: dict[str, float]) -> tuple[int, ...]:
        """The readings a State is made of, newest first."""
        return tuple(i for _, i in sorted((self._reading[n] for n in shown if n in self._reading), reverse=True))

    # ------------------------------------------------------------------ learning

    def _model(self, context: int) -> TransitionModel:
        model = self.models.get(context)
        if model is None:
            model = self.models[context] = TransitionModel((STAY, APPROACH, JUMP, *self.moves), gamma=self.s.gamma,
                                                           weights=self._weights, default_weight=self.s.other_weight)
        return model

    def _learn(self) -> None:
        """Every State and Reward of the chain since the last read becomes part of what it knows."""
        for node in self.feed.chain():
            if isinstance(node, Reward):
                self._pending.append((node.source, node.value))
                self._credit(node.t_ns, self._model(self.context).weight(node.source) * node.value)
                continue
            made = self._made.get(node.id)
            if made is None:  # a State this engine did not make: not one of its transitions
                self._prev, self._pending = None, []
                continue
            keys = [self._keys[a] for a in node.action_ids if a in self._keys]
            prev = self._prev
            if prev is not None and len(keys) == 1 and not made.interrupted and prev.context == made.context:
                if prev.cluster is not None and made.cluster is not None:
                    self._model(made.context).observe(prev.cluster, keys[0], made.cluster, self._pending)
            if made.vector is not None and not made.interrupted:
                self.goals.arrive(made.context, made.vector)
            self._prev, self._pending = made, []

    def _credit(self, t_ns: int, value: float) -> None:
        """Credit a weighted reward that came at ``t_ns`` to where the arm was then: the start of the
        macro-action running then plus its moves made before ``t_ns`` (a check at an instant comes
        before the micro-action that starts at it)."""
        plans = self._plans
        while len(plans) > 1 and plans[1].start_ns < t_ns:
            plans.pop(0)
        if not plans or plans[0].start_ns >= t_ns:
            return
        plan = plans[0]
        if plan.start is None or any(lo <= t_ns and hi > plan.since_ns for lo, hi in self._moves_of_world[-2:]):
            return  # where it was is unknown, or the world may have moved the arm since
        at = plan.start.copy()
        for call, motor, delta in plan.moves:
            if plan.start_ns + call * self.micro_ns < t_ns:
                low, high = self.ranges[self.motors[motor]]
                at[motor] = min(max(at[motor] + delta, low), high)
        self.goals.reward(plan.context, at, value)

    # ------------------------------------------------------------------ choosing

    def _choose(self, cluster: int | None) -> tuple[str, tuple[MicroCall, ...]]:
        self._read_in_macro = set()
        goal = self.goals.goal(self.context)
        stale = [m for m in self.motors if m not in self.fresh]
        if stale:
            if goal is None:
                return LOOK, tuple(self._read(m) for m in self.priorities.order(stale))
            calls = [self._move(m, d) for m, d in self._toward(goal, [m for m in self.motors if m in self.fresh])]
            calls += [self._read(m) for m in self.priorities.order(stale)]
            return RECOVER, tuple(calls[: self.s.recover_calls])
        if goal is None:
            moves = jump(self.belief, self.motors, self.ranges, self.s.jump_joints, self.s.jump_reach, self.ctx.rng,
                         around=self._nearest_goal(), near=self.s.jump_near, spread=self.s.jump_spread)
            return JUMP, self._fill([self._move(m, d) for m, d in moves], 2 * ((len(moves) + 2) // 2))
        rng = self.ctx.rng
        explore = rng.random() < self.epsilon
        self.epsilon = max(self.s.epsilon_floor, self.epsilon * self.s.epsilon_decay)
        if explore:
            key = self._curious(cluster, rng)
            _, motor, sign = key.split(":")
            return key, self._fill([self._move(motor, self.s.step if sign == "+" else -self.s.step)], 2)
        moves = self._toward(goal, self.motors)
        if not moves:
            first = self.priorities.order()[0]
            return STAY, (self._read(first), self._read(self._stalest(exclude=(first,))))
        return APPROACH, self._fill([self._move(m, d) for m, d in moves], 2)

    def _nearest_goal(self) -> np.ndarray | None:
        """Where a guided jump heads: the best point this context ever had (out of favour now), else
        the goal of the other context whose readings are nearest the current ones (None if none has one)."""
        mine = self.goals.best_ever(self.context)
        if mine is not None:
            return mine
        here = self.contexts.vector(self.context)
        best, best_distance = None, float("inf")
        for other in self.goals.contexts_with_goals():
            there = self.contexts.vector(other)
            if other == self.context or here is None or there is None or there.shape != here.shape:
                continue
            distance = float(np.linalg.norm(there - here))
            if distance < best_distance:
                best, best_distance = self.goals.goal(other), distance
        return best

    def _curious(self, cluster: int | None, rng: np.random.Generator) -> str:
        """The relative move least tried from this merged state (ties: a random one)."""
        model = self._model(self.context)
        visits = [model.visits(cluster, k) if cluster is not None else 0 for k in self.moves]
        least = min(visits)
        tied = [k for k, v in zip(self.moves, visits) if v == least]
        return tied[int(rng.integers(len(tied)))]

    def _toward(self, goal: np.ndarray, motors: list[str] | tuple[str, ...]) -> list[tuple[str, float]]:
        """Moves of ``motors`` onto the goal point, the farthest first (at most ``approach_step`` each)."""
        gaps = []
        for motor in motors:
            gap = float(goal[self.motors.index(motor)]) - self.belief[motor]
            if abs(gap) > self.s.approach_tolerance:
                gaps.append((-abs(gap), self.motors.index(motor), motor, gap))
        gaps.sort()
        limit = self.s.approach_step
        return [(motor, max(-limit, min(limit, gap))) for _, _, motor, gap in gaps]

    # ------------------------------------------------------------------ macro-actions

    def _fill(self, calls: list[MicroCall], at_least: int) -> tuple[MicroCall, ...]:
        """``calls`` and readings of the stalest motors it does not move, up to ``at_least`` calls."""
        moved = {c.params["motor"] for c in calls}
        while len(calls) < at_least:
            motor = self._stalest(exclude=tuple(moved))
            moved.add(motor)
            calls.append(self._read(motor))
        return tuple(calls)

    def _read(self, motor: str) -> MicroCall:
        self._read_in_macro.add(motor)
        if motor in self.fresh:
            self._expect[motor] = (self.belief[motor], self.belief[motor])
        return MicroCall("function_0005", {"motor": motor})

    def _move(self, motor: str, delta: float) -> MicroCall:
        at = self.belief[motor]
        if motor in self.fresh:
            self._expect[motor] = (min(at, at + delta), max(at, at + delta))
        return MicroCall("function_0007", {"motor": motor, "delta": float(delta)})

    def _stalest(self, exclude: tuple[str, ...] = ()) -> str:
        """The motor whose reading is oldest (never read first), in motor order among equals."""
        order = sorted((self._reading.get(m, (-1, -1)), i, m) for i, m in enumerate(self.motors) if m not in exclude)
        return order[0][2] if order else self.motors[0]

    # ------------------------------------------------------------------ for people and tests

    def summary(self) -> dict[str, Any]:
        return {"clusters": len(self.clusters), "contexts": max(1, len(self.contexts)), "decisions": self.decisions,
                "epsilon": self.epsilon, "counts": dict(sorted(self.counts.items())),
                "goals": {c: [round(float(v), 3) for v in self.goals.goal(c)] for c in self.goals.contexts_with_goals()},
                "priorities": {m: round(self.priorities.priority(m), 3) for m in self.motors}}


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
