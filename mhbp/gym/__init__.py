"""Gymnasium environments over mHBP runs: the door to RL libraries.

``import mhbp.gym`` registers three environments with Gymnasium (when it is installed:
``pip install mhbp[gym]``, or ``mhbp[rl]`` with Stable-Baselines3):

===================================  ==============================
id                                   task (``mhbp benchmark learning --task``)
===================================  ==============================
``mhbp/ArmOverHead-v0``              ``arm-over-head``
``mhbp/ArmOverHeadDistractor-v0``    ``arm-over-head-distractor``
``mhbp/Reach-v0``                    ``reach``
===================================  ==============================

Gymnasium 1.4 loads no plugins through entry points, so a program imports this module first
(``import mhbp.gym``), or names it in the id: ``gymnasium.make("mhbp.gym:mhbp/Reach-v0")`` imports
the module before the colon. The environment is :class:`mhbp.gym.env.MhbpEnv`; its engines
(:mod:`mhbp.gym.engine`) need no Gymnasium, so a replay of an environment's log needs none either.
"""

from __future__ import annotations

from typing import Any

from mhbp.gym.config import ENV_TASKS

__all__ = ["ENV_TASKS", "MhbpEnv", "register_envs"]

ENTRY_POINT = "mhbp.gym.env:MhbpEnv"


def register_envs() -> list[str]:
    """Register every id of :data:`ENV_TASKS` not yet in Gymnasium's registry; the ids registered."""
    import gymnasium  # deferred: optional (pip install mhbp[gym]); the engines need no Gymnasium

    done = []
    for env_id, task in ENV_TASKS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=ENTRY_POINT, kwargs={"task": task}, nondeterministic=False)
            done.append(env_id)
    return done


def __getattr__(name: str) -> Any:
    if name == "MhbpEnv":
        from mhbp.gym.env import MhbpEnv  # deferred: Gymnasium and MuJoCo, only when the class is asked for

        return MhbpEnv
    raise AttributeError(f"module 'mhbp.gym' has no attribute {name!r}")


try:
    import gymnasium as _gymnasium  # noqa: F401 - only to know whether it is installed
except ModuleNotFoundError:  # the engines (mhbp.gym.engine) work without it: a replay needs no Gymnasium
    pass
else:
    register_envs()
