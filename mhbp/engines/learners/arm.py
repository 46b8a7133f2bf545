"""What the right-arm learners share: moves, perception of the arm, rewards, ε, and their tick.

A learner knows the arm only from perceptions: the ``PerceptionRecorded`` readings of its
joints (each ``function_0007`` move perceives the moved joint with ``f0007_perceives``, a
``function_0005`` call perceives another) and the ``FeedbackGiven`` rewards, both through the
Agent's ``on_event`` hook. From the body it reads only the joints' declared ranges (static
facts of its own motors: the clipping and the normalisation need them), never a site or a
position.

One macro-action per decision: one ``function_0007`` relative move of one joint (``stay`` is a
move by 0 of a joint of the state, round robin) and, with ``look`` (the default), one
``function_0005`` reading of another joint of the state, round robin, so a reset is noticed at
the first decision after it even when one reading happens to match (with the benchmark's 0.5 s
ticks and 0.25 s micro-actions the two calls fill the tick). After a surprise (below) the
macro-action is a move by 0 and ``function_0005`` calls for the joints the learner needs to
perceive again. It predicts each reading of its own
macro-action (the clipped sum of what it believed and the move); a reading that differs means the
body was moved by something else (a new episode's reset), and every other joint is then stale
until perceived again.

What the task perceives for it (``PerceptionRecorded`` of source ``task``: the reach task's
``Target.x/y/z``) is its *context*: each distinct set of those readings is one context, part of
its state (a table, or a set of buffers, per context), and a fresh one means the world reset the
arm (a surprise). Every learner thus gets the same perception on every task: its joints (by
default all six of the right arm) and whatever the task perceives. While a joint of its state is unknown or stale the learner does not
decide: it perceives those joints. While its previous macro-action is still running, a tick does nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mhbp.actions.macro import direction_of
from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext
from mhbp.errors import ConfigError
from recorders.events import Event, FeedbackGiven, MacroActionCreated, MicroCall, PerceptionRecorded

RIGHT_ARM = ("RArmUsy", "RArmShx", "RArmEly", "RArmElx", "RArmUwy", "RArmMwx")
"""The six right-arm joints, shoulder to wrist."""
MATCH_TOLERANCE = 1e-9
"""A reading within this of the prediction (radians) is no surprise."""


@dataclass(frozen=True)
class Move:
    """One discrete action: move ``joint`` by ``delta`` radians; ``joint`` None is *stay*."""

    joint: str | None
    delta: float = 0.0

    @property
    def label(self) -> str:
        return "stay" if self.joint is None else f"{self.joint}{self.delta:+g}"


def action_set(joints: tuple[str, ...], delta: float) -> tuple[Move, ...]:
    """``stay``, then ``-delta`` and ``+delta`` of each joint in ``joints`` order (a fixed order)."""
    moves = [Move(None)]
    for joint in joints:
        moves += [Move(joint, -delta), Move(joint, delta)]
    return tuple(moves)


def normalised(values: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Joint positions mapped to [0, 1] by their ranges."""
    return (values - low) / (high - low)


def epsilon_at(t_ns: int, start: float, end: float, half_life_seconds: float) -> float:
    """ε after ``t_ns`` of simulation: from ``start`` halving its distance to ``end`` every half-life."""
    if half_life_seconds <= 0:
        return end
    return end + (start - end) * 0.5 ** (t_ns / 1e9 / half_life_seconds)


def pick_best(values: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the largest value; ties broken by one draw from ``rng`` among them in index order."""
    best = np.flatnonzero(values == values.max())
    return int(best[0]) if len(best) == 1 else int(best[rng.integers(len(best))])


def epsilon_greedy(values: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """A random index with probability ``epsilon``, else :func:`pick_best` (always one uniform draw first)."""
    if rng.random() < epsilon:
        return int(rng.integers(len(values)))
    return pick_best(values, rng)


class ArmSenses:
    """What a learner believes of its joints: their newest readings, which are stale, its own pending macro-action."""

    def __init__(self, joints: tuple[str, ...], ranges: dict[str, tuple[float, float]]) -> None:
        self.joints = joints
        self.low = np.array([ranges[j][0] for j in joints], dtype=float)
        self.high = np.array([ranges[j][1] for j in joints], dtype=float)
        self._index = {j: i for i, j in enumerate(joints)}
        self.values = np.zeros(len(joints))
        self.fresh = np.zeros(len(joints), dtype=bool)
        """Known and not stale: perceived since the last surprise."""
        self.action_id: int | None = None
        self.pending = 0
        """Readings of the learner's own latest macro-action not yet seen."""
        self._predicted: dict[str, float] = {}
        self._context: dict[str, float] = {}
        self._contexts: dict[tuple[tuple[str, float], ...], int] = {}
        self.context = 0
        """The current context's id (0 before, or without, any task perception)."""
        self.surprised = False
        """A reading differed from the prediction since :meth:`take_surprise` was last asked."""

    def expect(self, action_id: int, move: Move, readings: int) -> None:
        """The learner's macro-action ``action_id`` (``move``, then ``readings`` readings in all) is made:
        predict each reading."""
        self.action_id = action_id
        self.pending = readings
        self._predicted = {}
        for i, joint in enumerate(self.joints):
            if self.fresh[i]:
                self._predicted[joint] = float(self.values[i])
        if move.joint is not None and move.joint in self._predicted:
            i = self._index[move.joint]
            self._predicted[move.joint] = min(max(self._predicted[move.joint] + move.delta, self.low[i]), self.high[i])

    def observe(self, event: PerceptionRecorded) -> None:
        """A perception was logged: keep a reading of one of the joints; check one of the learner's
        own; a task perception is the context (and a reset)."""
        if event.source == "task":
            self._context[event.name] = float(event.value)
            key = tuple(sorted(self._context.items()))
            self.context = self._contexts.setdefault(key, len(self._contexts) + 1)
            self.surprised = True
            self.fresh[:] = False
            self._predicted.clear()
            return
        i = self._index.get(event.name)
        if i is None or event.source != "motor":
            return
        mine = self.action_id is not None and event.action_id == self.action_id
        if mine:
            self.pending = max(0, self.pending - 1)
            predicted = self._predicted.pop(event.name, None)
            if predicted is not None and abs(event.value - predicted) > MATCH_TOLERANCE:
                self.surprised = True
                self.fresh[:] = False
                self._predicted.clear()
        self.values[i] = event.value
        self.fresh[i] = True

    def needs(self, among: np.ndarray | None = None) -> tuple[str, ...]:
        """Joints (of the mask ``among``; default all) not perceived since the last surprise, in joint order."""
        mask = np.ones(len(self.joints), dtype=bool) if among is None else among
        return tuple(j for j, ok, used in zip(self.joints, self.fresh, mask) if used and not ok)

    def state(self, among: np.ndarray | None = None) -> np.ndarray | None:
        """The believed positions (radians, in joint order), or None while a joint of the mask
        ``among`` (default all) is unknown or stale; the other joints' values are then the newest readings."""
        fresh = self.fresh if among is None else self.fresh[among]
        return self.values.copy() if bool(fresh.all()) else None

    def take_surprise(self) -> bool:
        surprised, self.surprised = self.surprised, False
        return surprised


def check_arm_config(config: RunConfig, joints: tuple[str, ...], ranges: dict[str, tuple[float, float]],
                     table: str) -> None:
    """Refuse, in one line, a run where this learner could not move or perceive its joints."""
    if not joints:
        raise ConfigError(f"[engines.{table}] joints is empty", hint=f"name some of {', '.join(RIGHT_ARM)}")
    if len(set(joints)) != len(joints):
        raise ConfigError(f"[engines.{table}] joints names a joint twice: {list(joints)}")
    for joint in joints:
        if joint not in ranges:
            raise ConfigError(f"[engines.{table}] joints: the body has no motor '{joint}'",
                              hint=f"the right arm is {', '.join(RIGHT_ARM)}")
    ma = config.micro_actions
    for fn in ("function_0005", "function_0007"):
        if fn not in ma.enabled:
            raise ConfigError(f"engine '{table}' needs {fn}, which micro_actions.enabled leaves out",
                              hint=f"add \"{fn}\" to micro_actions.enabled")
    for field, motors in (("out_motors", ma.out_motors), ("in_motors", ma.in_motors)):
        missing = [j for j in joints if motors and j not in motors]
        if missing:
            raise ConfigError(f"engine '{table}' moves and perceives {', '.join(missing)}, which micro_actions.{field} leaves out",
                              hint=f"add them to micro_actions.{field} or remove them from [engines.{table}] joints")
    if not ma.f0007_keeps_position:
        raise ConfigError(f"engine '{table}' needs micro_actions.f0007_keeps_position = true (relative moves must add up)")


class ArmLearner:
    """The tick every right-arm learner runs; a subclass gives :meth:`decide` and :meth:`learn`.

    Settings it reads from the subclass's ``Config``: ``joints``, ``delta``, ``look``, ``epsilon_start``,
    ``epsilon_end``, ``epsilon_half_life_seconds``. :attr:`context` is the current context's id
    (see the module docstring)."""

    name = ""
    Config: Any = None

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.settings = ctx.settings if ctx.settings is not None else type(self).Config()
        s = self.settings
        ranges = {m: tuple(map(float, r)) for m, r in ctx.body.ranges.items()}
        check_arm_config(ctx.config, tuple(s.joints), ranges, self.name)
        self.joints: tuple[str, ...] = tuple(s.joints)
        self.senses = ArmSenses(self.joints, ranges)
        self.moves = action_set(self.joints, s.delta)
        self.in_state = self.state_mask()
        """Which joints a decision needs fresh (perceived since the last surprise)."""
        self._f0007_perceives = ctx.config.micro_actions.f0007_perceives
        self._reward = 0.0
        self._state_joints = tuple(j for j, used in zip(self.joints, self.in_state) if used)
        self._looks = 0
        self.decisions = 0
        self.decided_last = False
        """Whether the previous macro-action was a decision (not a perception-only one)."""

    @property
    def context(self) -> int:
        """The id of what the task perceives now (0 without a task perception)."""
        return self.senses.context

    # ------------------------------------------------------------------ hook and tick
    def on_event(self, index: int, event: Event) -> None:
        """Perceptions of the joints and rewards; every other event is ignored."""
        if isinstance(event, PerceptionRecorded):
            self.senses.observe(event)
        elif isinstance(event, FeedbackGiven):
            self._reward += event.value

    def tick(self, now_ns: int) -> list[Event]:
        if self.senses.pending:
            return []  # the previous macro-action still runs: its outcome is not known yet
        reward, self._reward = self._reward, 0.0
        surprised = self.senses.take_surprise()
        state = self.senses.state(self.in_state)
        self.learn(reward, state, surprised)
        self.decided_last = state is not None
        if state is None:
            need = self.senses.needs(self.in_state)
            return [self._macro(now_ns, Move(need[0], 0.0), need[1:])]
        epsilon = epsilon_at(now_ns, self.settings.epsilon_start, self.settings.epsilon_end,
                             self.settings.epsilon_half_life_seconds)
        choice = self.decide(state, epsilon)
        self.decisions += 1
        move = self.moves[choice]
        if move.joint is None:
            move = Move(self._next_look(None), 0.0)
        look = (self._next_look(move.joint),) if self.settings.look and len(self._state_joints) > 1 else ()
        return [self._macro(now_ns, move, look)]

    def _next_look(self, skip: str | None) -> str:
        """The next joint of the state, round robin, other than ``skip``."""
        while True:
            joint = self._state_joints[self._looks % len(self._state_joints)]
            self._looks += 1
            if joint != skip:
                return joint

    # ------------------------------------------------------------------ the learner's part
    def state_mask(self) -> np.ndarray:
        """Which of :attr:`joints` the learner's state holds (all, unless a subclass says otherwise)."""
        return np.ones(len(self.joints), dtype=bool)

    def decide(self, state: np.ndarray, epsilon: float) -> int:
        """Index into :attr:`moves` for believed positions ``state``; remembers it for :meth:`learn`."""
        raise NotImplementedError

    def learn(self, reward: float, state: np.ndarray | None, surprised: bool) -> None:
        """The outcome of the previous decision (if any): ``reward`` since it, the new ``state``
        (None while perceiving), ``surprised`` when the body was moved from outside meanwhile."""
        raise NotImplementedError

    # ------------------------------------------------------------------ macro-actions
    def _macro(self, now_ns: int, move: Move, perceive: tuple[str, ...]) -> MacroActionCreated:
        assert move.joint is not None
        calls = [MicroCall("function_0007", {"motor": move.joint, "delta": float(move.delta)})]
        extra = perceive if self._f0007_perceives else (move.joint, *perceive)
        calls += [MicroCall("function_0005", {"motor": joint}) for joint in extra]
        action_id = self.ctx.ids.next()
        self.senses.expect(action_id, move, readings=len(extra) + (1 if self._f0007_perceives else 0))
        return MacroActionCreated(t_ns=now_ns, action_id=action_id, engine=self.name, calls=tuple(calls),
                                  direction=direction_of(calls))
