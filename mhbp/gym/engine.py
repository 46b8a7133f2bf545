"""The engines an agent outside mHBP drives: ``gym`` (whoever steps a Gymnasium environment of
:mod:`mhbp.gym`) and ``ppo``/``dqn`` (Stable-Baselines3, trained through that environment by the
benchmark, :mod:`mhbp.gym.sb3`). This module needs neither Gymnasium nor torch: a replay builds
these engines from a log's header and gives them the logged actions.

The engine is the benchmark learners' body without their mind (:mod:`mhbp.engines.learners.arm`):
the same action set (``stay``, then ``-delta`` and ``+delta`` of each of the six right-arm joints,
:func:`~mhbp.engines.learners.arm.action_set`), the same macro-action per decision (one
``function_0007`` relative move — ``stay`` is a move by 0 of the next joint round robin — and, with
``look``, one ``function_0005`` reading of the next joint round robin), the same perception of the
arm (:class:`~mhbp.engines.learners.arm.ArmSenses`: only its own readings; a reading that differs from
its prediction makes every joint stale) and the rewards it is given (``FeedbackGiven``, summed
between decisions). What the task perceives (``PerceptionRecorded`` of source ``task``: the reach
task's ``Target.x/y/z``) is kept as the newest value of each name.

A decision waits for the outside agent: at a tick where it would decide, :meth:`wants_action` is
true and the loop pauses for the action (:mod:`mhbp.run.agent`), logged as ``ActionChosen``. It
does not decide while its previous macro-action runs, nor while a joint is unknown or stale: it
perceives those first (a move by 0 of the first and readings of the rest). A Gymnasium agent is
told when an episode ends (``truncated``), so the engine knows the task's episode boundaries (from
``task.episode_seconds``): at its first tick in a new episode every joint is stale, and the first
decision of an episode comes after one look at all six (1.5 s with the benchmark's timing) — the
look the learners take once their first reading of an episode surprises them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mhbp.actions.macro import direction_of
from mhbp.config.fields import ranged
from mhbp.engines.base import EngineContext
from mhbp.engines.learners.arm import ArmSenses, Move, action_set, check_arm_config
from mhbp.errors import ConfigError
from mhbp.tasks.poses import RIGHT_ARM, ns
from recorders.events import ActionChosen, Event, FeedbackGiven, MacroActionCreated, MicroCall, PerceptionRecorded

__all__ = ["DqnConfig", "DqnEngine", "GymConfig", "GymEngine", "PpoConfig", "PpoEngine"]


@dataclass(frozen=True)
class GymConfig:
    """``[engines.gym]``: the action set and what a decision perceives (the benchmark learners' defaults)."""

    delta: float = ranged(0.6, 0.0, 3.14, low_open=True)
    """Radians of one relative move."""
    look: bool = True
    """Each decision also reads one other joint (round robin), as the learners do."""


class GymEngine:
    """An actuator for an outside agent's actions on the right arm (see the module docstring)."""

    name = "gym"
    Config = GymConfig
    driver: str | None = None
    """``"module:function"`` that drives a recording of this engine (``mhbp.run.record.external_driver``);
    None: only a Gymnasium user does."""

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.settings = ctx.settings if ctx.settings is not None else type(self).Config()
        ranges = {m: tuple(map(float, r)) for m, r in ctx.body.ranges.items()}
        check_arm_config(ctx.config, RIGHT_ARM, ranges, self.name)
        self.joints = RIGHT_ARM
        self.senses = ArmSenses(RIGHT_ARM, ranges)
        self.moves: tuple[Move, ...] = action_set(RIGHT_ARM, float(self.settings.delta))
        task = ctx.config.task
        self._episode_ns = ns(task.episode_seconds) if task.kind != "none" else 0
        self._episode = -1
        self._f0007_perceives = ctx.config.micro_actions.f0007_perceives
        self._looks = 0
        self._action: int | None = None
        self._reward = 0.0
        self.task_values: dict[str, float] = {}
        """What the task perceives: name → newest value (``Target.x`` …)."""
        self.decisions = 0

    # ------------------------------------------------------------------ what it perceives
    def on_event(self, index: int, event: Event) -> None:
        """Readings of the arm, the task's perceptions and rewards; every other event is ignored."""
        if isinstance(event, PerceptionRecorded):
            if event.source == "task":
                self.task_values[event.name] = float(event.value)
            else:
                self.senses.observe(event)
        elif isinstance(event, FeedbackGiven):
            self._reward += event.value

    def take_reward(self) -> float:
        """The rewards given since this was last asked."""
        reward, self._reward = self._reward, 0.0
        return reward

    def joint_values(self) -> np.ndarray:
        """The newest reading of each right-arm joint (radians, :data:`RIGHT_ARM` order; 0 before the first)."""
        return self.senses.values.copy()

    # ------------------------------------------------------------------ the loop's side
    def _sync_episode(self, now_ns: int) -> None:
        episode = now_ns // self._episode_ns if self._episode_ns else 0
        if episode != self._episode:
            self._episode = episode
            self.senses.fresh[:] = False  # the environment reset the arm: perceive it again

    def wants_action(self, now_ns: int) -> bool:
        """Whether the tick at ``now_ns`` decides (so the loop waits for the outside agent's action)."""
        if self.senses.pending:
            return False
        self._sync_episode(now_ns)
        return self.senses.state() is not None

    def check_action(self, action: object) -> int:
        """``action`` as an index into :attr:`moves`, or a one-line error."""
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)) \
                or not 0 <= int(action) < len(self.moves):
            raise ConfigError(f"engine '{self.name}': action {action!r} is not one of its {len(self.moves)} actions",
                              hint=f"give an integer from 0 to {len(self.moves) - 1} "
                                   f"({', '.join(f'{i} {m.label}' for i, m in enumerate(self.moves[:3]))} …)")
        return int(action)

    def choose(self, now_ns: int, action: int) -> ActionChosen:
        """Take the outside agent's ``action`` for this tick; the event the loop logs for it."""
        index = self.check_action(action)
        self._action = index
        return ActionChosen(t_ns=now_ns, engine=self.name, action=index, label=self.moves[index].label)

    def tick(self, now_ns: int) -> list[Event]:
        if self.senses.pending:
            return []  # the previous macro-action still runs
        self._sync_episode(now_ns)
        self.senses.take_surprise()
        if self.senses.state() is None:
            need = self.senses.needs()
            return [self._macro(now_ns, Move(need[0], 0.0), need[1:])]
        action, self._action = self._action, None
        if action is None:
            raise ConfigError(f"engine '{self.name}' decides at t={now_ns / 1e9:.3f} s without an action",
                              hint="the agent loop gives one (ActionChosen) before this tick")
        self.decisions += 1
        move = self.moves[action]
        if move.joint is None:
            move = Move(self._next_look(None), 0.0)
        look = (self._next_look(move.joint),) if self.settings.look else ()
        return [self._macro(now_ns, move, look)]

    def _next_look(self, skip: str | None) -> str:
        """The next right-arm joint, round robin, other than ``skip``."""
        while True:
            joint = self.joints[self._looks % len(self.joints)]
            self._looks += 1
            if joint != skip:
                return joint

    def _macro(self, now_ns: int, move: Move, perceive: tuple[str, ...]) -> MacroActionCreated:
        assert move.joint is not None
        calls = [MicroCall("function_0007", {"motor": move.joint, "delta": float(move.delta)})]
        extra = perceive if self._f0007_perceives else (move.joint, *perceive)
        calls += [MicroCall("function_0005", {"motor": joint}) for joint in extra]
        action_id = self.ctx.ids.next()
        self.senses.expect(action_id, move, readings=len(extra) + (1 if self._f0007_perceives else 0))
        return MacroActionCreated(t_ns=now_ns, action_id=action_id, engine=self.name, calls=tuple(calls),
                                  direction=direction_of(calls))


@dataclass(frozen=True)
class PpoConfig:
    """``[engines.ppo]``: the action set (as ``[engines.gym]``) and Stable-Baselines3 PPO's settings.

    SB3's defaults, except ``n_steps`` (2048 → 256): a 30-minute run has about 3,300 decisions, so
    the default would update the policy once."""

    delta: float = ranged(0.6, 0.0, 3.14, low_open=True)
    look: bool = True
    learning_rate: float = ranged(3e-4, 0.0, 1.0, low_open=True)
    n_steps: int = ranged(256, 2, 1_000_000)
    batch_size: int = ranged(64, 2, 1_000_000)
    n_epochs: int = ranged(10, 1, 1000)
    gamma: float = ranged(0.99, 0.0, 1.0)
    gae_lambda: float = ranged(0.95, 0.0, 1.0)
    clip_range: float = ranged(0.2, 0.0, 10.0, low_open=True)
    ent_coef: float = ranged(0.0, 0.0, 10.0)
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden layers of the policy and value networks (SB3's MlpPolicy default)."""


@dataclass(frozen=True)
class DqnConfig:
    """``[engines.dqn]``: the action set (as ``[engines.gym]``) and Stable-Baselines3 DQN's settings.

    SB3's defaults, except those sized for a million steps: ``buffer_size`` 1,000,000 → 100,000,
    ``target_update_interval`` 10,000 → 500 decisions (a 30-minute run has about 3,300), and
    ``exploration_fraction`` 0.1 of a run's decisions (``train`` gives SB3 the run's length)."""

    delta: float = ranged(0.6, 0.0, 3.14, low_open=True)
    look: bool = True
    learning_rate: float = ranged(1e-4, 0.0, 1.0, low_open=True)
    buffer_size: int = ranged(100_000, 1, 100_000_000)
    learning_starts: int = ranged(100, 0, 100_000_000)
    batch_size: int = ranged(32, 1, 1_000_000)
    gamma: float = ranged(0.99, 0.0, 1.0)
    train_freq: int = ranged(4, 1, 1_000_000)
    gradient_steps: int = ranged(1, 1, 1_000_000)
    target_update_interval: int = ranged(500, 1, 100_000_000)
    exploration_fraction: float = ranged(0.1, 0.0, 1.0)
    exploration_initial_eps: float = ranged(1.0, 0.0, 1.0)
    exploration_final_eps: float = ranged(0.05, 0.0, 1.0)
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden layers of the Q-network (SB3's MlpPolicy default)."""


class PpoEngine(GymEngine):
    """``gym``'s actuator, driven by a Stable-Baselines3 PPO trained through the environment (``mhbp[rl]``)."""

    name = "ppo"
    Config = PpoConfig
    driver = "mhbp.gym.sb3:drive"


class DqnEngine(GymEngine):
    """``gym``'s actuator, driven by a Stable-Baselines3 DQN trained through the environment (``mhbp[rl]``)."""

    name = "dqn"
    Config = DqnConfig
    driver = "mhbp.gym.sb3:drive"
