"""Stable-Baselines3 through the environments: the benchmark's deep-RL agents ``ppo`` and ``dqn``
(``pip install 'mhbp[rl]'``; the core install needs neither torch nor SB3).

:func:`drive` is the driver of the ``ppo`` and ``dqn`` engines (:func:`mhbp.run.record.external_driver`):
given the open session of a run (a benchmark run, or ``mhbp record`` of such a config) it steps
that session through :meth:`MhbpEnv.over` — the very environment a Gymnasium user gets — with an
SB3 model built from the engine's settings (``[engines.ppo]`` / ``[engines.dqn]``, which the run
header carries), and trains it until the run's loop ends: one run, one log, scored like every
other agent's. Training is on the CPU with one torch thread, seeded with the run's seed (SB3's
``seed=``; a seed beyond 32 bits, which numpy's global seeding refuses, is reduced modulo 2**32),
so two runs of the same config and seed give the same log on the same machine and versions.
"""

from __future__ import annotations

import math
from typing import Any

from mhbp.errors import ConfigError
from mhbp.run.session import Session

ALGORITHMS = ("ppo", "dqn")
INSTALL_HINT = "install the optional extra: pip install 'mhbp[rl]' (with -c constraints.txt for the pinned versions)"


def require_sb3() -> tuple[Any, Any]:
    """``(torch, stable_baselines3)``, or a one-line error saying how to install them."""
    try:
        # deferred: the optional extra, imported only by a run that trains
        import stable_baselines3
        import torch
    except ModuleNotFoundError as exc:
        raise ConfigError(f"the deep-RL agents need Stable-Baselines3 and torch, and {exc.name!r} is not installed",
                          hint=INSTALL_HINT) from None
    return torch, stable_baselines3


def sb3_seed(seed: int) -> int:
    """The seed SB3 gets for a run's seed (numpy's global seeding takes 32 bits)."""
    return seed % 2**32


def decisions_bound(session: Session) -> int:
    """More environment steps than the run can have (a step lasts at least one engine interval)."""
    config = session.config
    return int(math.ceil(config.run.sim_seconds / config.engines.interval_seconds)) + 2


def build_model(algorithm: str, env: Any, settings: Any, seed: int) -> Any:
    """The SB3 model of ``algorithm`` (``ppo`` or ``dqn``) for ``env`` with the engine's ``settings``."""
    torch, sb3 = require_sb3()
    torch.set_num_threads(1)
    policy_kwargs = {"net_arch": list(settings.net_arch)}
    common = {"policy": "MlpPolicy", "env": env, "seed": sb3_seed(seed), "device": "cpu", "verbose": 0,
              "policy_kwargs": policy_kwargs, "learning_rate": settings.learning_rate, "gamma": settings.gamma,
              "batch_size": settings.batch_size}
    if algorithm == "ppo":
        return sb3.PPO(n_steps=settings.n_steps, n_epochs=settings.n_epochs, gae_lambda=settings.gae_lambda,
                       clip_range=settings.clip_range, ent_coef=settings.ent_coef, **common)
    if algorithm == "dqn":
        return sb3.DQN(buffer_size=settings.buffer_size, learning_starts=settings.learning_starts,
                       train_freq=settings.train_freq, gradient_steps=settings.gradient_steps,
                       target_update_interval=settings.target_update_interval,
                       exploration_fraction=settings.exploration_fraction,
                       exploration_initial_eps=settings.exploration_initial_eps,
                       exploration_final_eps=settings.exploration_final_eps, **common)
    raise ConfigError(f"no Stable-Baselines3 algorithm {algorithm!r}", hint=f"use one of {', '.join(ALGORITHMS)}")


def drive(session: Session) -> None:
    """Train the run's SB3 agent through the environment until the run's loop ends (module docstring)."""
    _, sb3 = require_sb3()
    from stable_baselines3.common.callbacks import BaseCallback  # deferred: the optional extra (require_sb3)

    from mhbp.gym.env import MhbpEnv  # deferred: Gymnasium, which the extra brings

    env = MhbpEnv.over(session)
    algorithm = env.engine_name
    settings = session.config.engines.settings(algorithm)
    if settings is None:
        raise ConfigError(f"the run header has no [engines.{algorithm}] table")

    class UntilTheRunEnds(BaseCallback):
        def _on_step(self) -> bool:
            return not env.run_over

    model = build_model(algorithm, env, settings, session.seed)
    model.learn(total_timesteps=decisions_bound(session), callback=UntilTheRunEnds())
    if not env.run_over:  # pragma: no cover - decisions_bound is an upper bound
        raise ConfigError(f"{algorithm} stopped training before the run ended (at t={session.time_ns / 1e9:.3f} s)")
