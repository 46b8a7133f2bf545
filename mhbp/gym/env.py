"""The Gymnasium environment over an mHBP run (:class:`MhbpEnv`): every step goes through the session
that ``mhbp record`` runs, and every run is an mHBP log.

- **Observation**: what the agent perceives — the newest reading of each of the six right-arm
  joints (radians, ``RArmUsy, RArmShx, RArmEly, RArmElx, RArmUwy, RArmMwx``), then what the task
  perceives (``reach``: ``Target.x/y/z`` in metres); a ``Box`` of float32 bounded by the joints'
  ranges and the reach targets' extent (a reading is clipped into it; the log keeps the exact one).
- **Action**: ``Discrete(13)``, the benchmark learners' action set: 0 = stay, ``2i + 1`` = joint
  ``i`` by ``-delta``, ``2i + 2`` = joint ``i`` by ``+delta`` (joints in the order above, ``delta``
  0.6 rad). Each becomes one macro-action (the move and one reading, :mod:`mhbp.gym.engine`),
  logged after an ``ActionChosen`` at the simulation time it is applied.
- **Step**: one decision interval — from one decision to the next (0.5 simulated s), or to the end
  of the episode or of the run. **Reward**: every reward given meanwhile (``FeedbackGiven``: the
  task's +10 per held check; in the distractor also pain −0.5 and painless moves +0.5), so the check
  at the next decision's instant counts for this action.
- **Episodes**: the task's 20 s episodes. An episode never terminates (``terminated`` is always
  False); it is ``truncated`` when the task starts the next one or the run ends. The first
  observation of an episode comes after the agent looked at all six joints (the arm was reset).
- **Runs and seeds**: a run lasts ``minutes`` simulated minutes (default 30) and is one log.
  ``reset(seed=s)`` starts a new run with seed ``s`` (the run's seed); ``reset()`` after an
  episode was truncated goes on with the run's next episode; otherwise (the first reset without
  a seed, a run that ended, an episode left unfinished) it starts a new run whose seed is drawn
  from the environment's ``np_random`` (so a seeded environment stays deterministic). A new run
  ends the previous one's log (``interrupted`` when it had not reached its end); :meth:`close`
  ends the last.
- **Logs**: in ``log_dir`` (default ``./mhbp-gym-logs``, made if missing), named ``<run id>.mcap``
  (``<run id>-2.mcap`` … when that name is taken: a log is never replaced), or at ``log_path``
  for an environment that makes one run. ``mhbp replay``, ``project``, ``render`` and the
  benchmark's measure read them like any other log.

Rendering: none while stepping (``render_mode`` None); ``mhbp render LOG`` makes the video of a run.
"""

from __future__ import annotations

import itertools
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from mhbp.body import load_body
from mhbp.errors import ConfigError, LogError, did_you_mean
from mhbp.gym.config import check_log_options, check_minutes, check_task, env_config, observation_bounds
from mhbp.run.header import run_id_for
from mhbp.run.options import MAX_SEED
from mhbp.run.record import open_recording
from mhbp.run.session import Session

__all__ = ["DEFAULT_LOG_DIR", "MhbpEnv"]

DEFAULT_LOG_DIR = Path("mhbp-gym-logs")
"""Where an environment writes its runs' logs unless told otherwise (relative to the working folder)."""
OPTIONS = ("task", "minutes", "log_dir", "log_path", "delta", "look", "render_mode")
_MAX_NAMES = 10_000


class MhbpEnv(gymnasium.Env):
    """An mHBP task as a Gymnasium environment (see the module docstring)."""

    metadata: dict[str, Any] = {"render_modes": [], "render_fps": None}

    def __init__(self, task: str = "arm-over-head", *, minutes: float = 30.0, log_dir: str | Path | None = None,
                 log_path: str | Path | None = None, delta: float = 0.6, look: bool = True,
                 render_mode: str | None = None, **unknown: Any) -> None:
        if unknown:
            name = sorted(unknown)[0]
            raise ConfigError(f"unknown option {name!r} of the mHBP environment{did_you_mean(name, OPTIONS)}",
                              hint=f"its options are {', '.join(OPTIONS)}")
        if render_mode is not None:
            raise ConfigError(f"render_mode {render_mode!r}: the mHBP environment renders nothing while it steps",
                              hint="leave render_mode None and make a video of a run's log with 'mhbp render LOG'")
        if not isinstance(look, bool):
            raise ConfigError(f"look = {look!r} must be true or false")
        self.task = check_task(task)
        self.minutes = check_minutes(minutes)
        folder, path = check_log_options(log_dir, log_path)
        self.log_dir = folder if folder is not None or path is not None else DEFAULT_LOG_DIR
        self._log_path = path
        self._body_sha256: str | None = None
        self.config = env_config(self.task, self.minutes, "gym", {"delta": delta, "look": look})
        self.render_mode = render_mode
        self._setup_spaces()
        self._bound = False
        self._runs = ExitStack()
        self._recording: Any = None
        self.session: Session | None = None
        self.log_path: Path | None = None
        """The current (or last) run's log (its ``.partial`` while the run goes on)."""
        self.logs: list[Path] = []
        """Every finished log of this environment, in order."""
        self._reset_state()

    @classmethod
    def over(cls, session: Session) -> MhbpEnv:
        """An environment that steps an open session (one run, which the caller records and closes),
        as the benchmark's Stable-Baselines3 agents use it (:mod:`mhbp.gym.sb3`)."""
        driven = [name for name, engine in session.engines.items() if hasattr(engine, "wants_action")]
        if len(driven) != 1:
            raise ConfigError(f"the session has {len(driven)} engines driven from outside ({', '.join(driven) or 'none'}); "
                              "an environment steps exactly one")
        env = cls.__new__(cls)
        env.task = session.config.task.kind
        check_task(env.task)
        env.minutes = session.config.run.sim_seconds / 60.0
        env.config = session.config
        env.render_mode = None
        env._setup_spaces()
        env._bound = True
        env._runs = ExitStack()
        env._recording = None
        env.session = session
        env.log_path = None
        env.logs = []
        env._log_path = None
        env.log_dir = None
        env._reset_state()
        env._engine_name = driven[0]
        env._engine = session.engines[driven[0]]
        return env

    def _setup_spaces(self) -> None:
        low, high, names = observation_bounds(self.config)
        self.observation_names = names
        """What each observation entry is (joint names, then the task's perceptions)."""
        self.observation_space = spaces.Box(low=low, high=high, dtype=np.float32)
        self.action_space = spaces.Discrete(13)
        self._engine_name = "gym"

    @property
    def engine_name(self) -> str:
        """The engine this environment drives (``gym``, or ``ppo``/``dqn`` under :meth:`over`)."""
        return self._engine_name

    def _reset_state(self) -> None:
        self._episode: int | None = None
        self._episode_over = False
        self._started = False
        self.run_over = False
        """True once the run's loop has ended (a bound environment can go no further)."""
        self._last_obs = np.zeros(self.observation_space.shape, dtype=np.float32)

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if options:
            raise ConfigError(f"reset(options=…): the mHBP environment takes no reset options, got {sorted(options)}")
        if self._bound:
            return self._reset_bound(seed)
        if seed is not None or not self._can_continue() or not self._to_first_decision():
            run_seed = seed if seed is not None else int(self.np_random.integers(0, MAX_SEED, endpoint=True))
            self._open_run(run_seed)
            if not self._to_first_decision():
                raise ConfigError(f"a run of {self.minutes:g} simulated minutes ends before its first decision",
                                  hint="give the environment more minutes")
        return self._observe(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        session = self.session
        if session is None or session.pause is None or not session.pause.wants_action or self._episode_over:
            raise gymnasium.error.ResetNeeded("the episode has ended (or never began): call reset() before step()")
        session.act(action if not isinstance(action, np.ndarray) else action.item())
        ended = self._run_to_decision()
        reward = float(self._engine.take_reward())
        if ended:
            self._episode_over = True
        return self._observe(), reward, False, ended, self._info()

    def render(self) -> None:
        return None

    def close(self) -> None:
        """End the current run's log (``interrupted`` if the run had not ended); safe to call twice."""
        self._close_run()

    # ------------------------------------------------------------------ runs
    def _can_continue(self) -> bool:
        return self.session is not None and self._episode_over and not self.run_over

    def _reset_bound(self, seed: int | None) -> tuple[np.ndarray, dict[str, Any]]:
        session = self.session
        assert session is not None
        if not self._started:  # the run's seed is the header's: a seed given here only seeds np_random
            self._to_first_decision()
        elif not self.run_over and (self._episode_over or session.pause is None or not session.pause.wants_action):
            self._to_first_decision()
        return self._observe(), self._info()

    def _open_run(self, seed: int) -> None:
        self._close_run()
        target_names = self._targets_for(seed)
        last_error: LogError | None = None
        for target in target_names:
            try:
                recording = self._runs.enter_context(
                    open_recording(self.config, seed, out=target, graph="none", handle_sigint=False))
            except LogError as exc:  # taken by another run meanwhile: the next free name
                last_error = exc
                if self._log_path is not None:
                    raise
                continue
            break
        else:
            raise LogError(f"no free log name for run seed {seed} in {self.log_dir}: {last_error}")
        self._recording = recording
        self.session = recording.session
        self.log_path = target
        self._engine = self.session.engines[self._engine_name]
        self._reset_state()

    def _targets_for(self, seed: int) -> list[Path]:
        """Where the next run's log may go, in order of preference (see the module docstring)."""
        if self._log_path is not None:
            if self.logs or self._recording is not None:
                raise ConfigError(f"log_path {self._log_path} names the log of one run, and this environment starts another",
                                  hint="give log_dir instead: every run's log goes there")
            return [self._log_path]
        folder = self.log_dir
        assert folder is not None
        folder.mkdir(exist_ok=True)
        if self._body_sha256 is None:
            self._body_sha256 = load_body(self.config.body.path).sha256
        run_id = run_id_for(self.config, seed, self._body_sha256)
        names = itertools.chain([folder / f"{run_id}.mcap"], (folder / f"{run_id}-{k}.mcap" for k in range(2, _MAX_NAMES)))
        free = (p for p in names if not p.exists() and not p.with_name(p.name + ".partial").exists())
        return list(itertools.islice(free, 3))

    def _close_run(self) -> None:
        recording = self._recording
        if recording is None:
            return
        self._recording = None
        try:
            self._runs.close()
        finally:
            self._runs = ExitStack()
            if recording.result is not None:
                self.logs.append(recording.result.path)
                self.log_path = recording.result.path

    # ------------------------------------------------------------------ stepping
    def _to_first_decision(self) -> bool:
        """Step to the next decision, through whatever episode boundary comes first; False if the run ends first."""
        session = self.session
        assert session is not None
        self._started = True
        self._episode_over = False
        if session.pause is None or not session.pause.wants_action:
            while True:
                pause = session.step()
                if pause is None:
                    self.run_over = True
                    self._episode_over = True
                    return False
                if pause.wants_action and pause.engine == self._engine_name:
                    break
        self._engine.take_reward()  # rewards before the episode's first decision belong to no action
        self._episode = session.task.episode
        return True

    def _run_to_decision(self) -> bool:
        """Step to the next decision; True when the episode or the run ended first."""
        session = self.session
        assert session is not None
        while True:
            pause = session.step()
            if pause is None:
                self.run_over = True
                return True
            if session.task.episode != self._episode:
                return True
            if pause.wants_action and pause.engine == self._engine_name:
                return False

    def _observe(self) -> np.ndarray:
        engine = getattr(self, "_engine", None)
        if engine is None:
            return self._last_obs.copy()
        values = list(engine.joint_values())
        values += [engine.task_values.get(name, 0.0) for name in self.observation_names[len(values):]]
        obs = np.clip(np.asarray(values, dtype=np.float32), self.observation_space.low, self.observation_space.high)
        self._last_obs = obs
        return obs.copy()

    def _info(self) -> dict[str, Any]:
        session = self.session
        if session is None:
            return {}
        episode = self._episode if self._episode is not None else session.task.episode
        return {"t_s": session.time_ns / 1e9, "task_episode": int(episode), "run_over": self.run_over}
