"""The run config of an environment's run, and the checks on an environment's options (no Gymnasium here).

An environment's run is a benchmark run (:func:`mhbp.benchmark.agents.benchmark_config`): the
same base config, body, micro-actions, task, pain and run length as every engine agent of the
benchmark (the ``random-walk`` preset's config, whose only engine is replaced), with one extra
engine driven from outside — ``gym`` for a Gymnasium user, ``ppo``/``dqn`` for the benchmark's
Stable-Baselines3 agents.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from mhbp.benchmark.agents import TASKS, benchmark_config
from mhbp.body import load_body
from mhbp.config.engine_tables import settings_tables
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, did_you_mean
from mhbp.tasks.environment import TARGET_NAMES
from mhbp.tasks.poses import REACH_TARGETS, RIGHT_ARM

ENV_TASKS = {
    "mhbp/ArmOverHead-v0": "arm-over-head",
    "mhbp/ArmOverHeadDistractor-v0": "arm-over-head-distractor",
    "mhbp/Reach-v0": "reach",
}
"""Each environment id and the benchmark task it runs."""
TASK_PERCEPTIONS: dict[str, tuple[str, ...]] = {"reach": TARGET_NAMES}
"""What each task perceives for the agent (``PerceptionRecorded`` of source ``task``), beyond the arm."""
MAX_MINUTES = 1440.0
_BASE_AGENT = "random-walk"
"""The benchmark preset whose config (every engine agent's) an environment's run starts from."""


def check_task(task: object) -> str:
    if not isinstance(task, str) or task not in TASKS:
        raise ConfigError(f"task {task!r} is not a benchmark task{did_you_mean(str(task), TASKS)}",
                          hint=f"use one of {', '.join(TASKS)} (or an id: {', '.join(ENV_TASKS)})")
    return task


def check_minutes(minutes: object) -> float:
    """A run's length in simulated minutes: a number in (0, 1440]."""
    if isinstance(minutes, bool) or not isinstance(minutes, (int, float)) or not math.isfinite(minutes) \
            or not 0 < minutes <= MAX_MINUTES:
        raise ConfigError(f"minutes = {minutes!r} must be a number of simulated minutes in (0, {MAX_MINUTES:g}]",
                          hint="e.g. minutes=30 (each run of the environment lasts that long)")
    return float(minutes)


def env_config(task: str, minutes: float, engine: str = "gym", settings: dict[str, Any] | None = None) -> RunConfig:
    """The config of one environment run: ``engine`` (with ``settings`` for its table) on ``task``
    for ``minutes`` simulated minutes (see the module docstring)."""
    config = benchmark_config(check_task(task), _BASE_AGENT, check_minutes(minutes))
    where = f"environment {task!r}"
    tables = {name: value for name, value in config.engines.tables if name != _BASE_AGENT}
    tables.update(settings_tables(where, {"extra": (engine,), **({engine: dict(settings)} if settings else {})}))
    engines = dataclasses.replace(config.engines, extra=(engine,), tables=tuple(sorted(tables.items())))
    return dataclasses.replace(config, engines=engines, experiment=f"{task}-{engine}",
                               description=f"the '{engine}' engine on {task}, driven from outside (mhbp.gym)")


def observation_bounds(config: RunConfig) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Low and high bounds (float32) and names of an observation: the six right-arm joints (their
    ranges on the run's body), then what the task perceives (the reach targets' extent)."""
    body = load_body(config.body.path)
    ranges = {j.name: tuple(map(float, j.range)) for j in body.joints}
    low = [ranges[j][0] for j in RIGHT_ARM]
    high = [ranges[j][1] for j in RIGHT_ARM]
    extra = TASK_PERCEPTIONS.get(config.task.kind, ())
    if extra:
        targets = np.asarray(REACH_TARGETS, dtype=float)
        low += list(targets.min(axis=0))
        high += list(targets.max(axis=0))
    return np.asarray(low, dtype=np.float32), np.asarray(high, dtype=np.float32), (*RIGHT_ARM, *extra)


def check_log_options(log_dir: object, log_path: object) -> tuple[Path | None, Path | None]:
    """``log_dir`` (a folder, made if its parent exists) or ``log_path`` (one run's log file), not both."""
    if log_dir is not None and log_path is not None:
        raise ConfigError("give log_dir or log_path, not both",
                          hint="log_dir: a folder for every run's log; log_path: the file of the first run's log")
    for name, value in (("log_dir", log_dir), ("log_path", log_path)):
        if value is not None and not isinstance(value, (str, Path)):
            raise ConfigError(f"{name} = {value!r} must be a path (str or pathlib.Path)")
    folder = Path(log_dir) if log_dir is not None else None
    path = Path(log_path) if log_path is not None else None
    if folder is not None and folder.exists() and not folder.is_dir():
        raise ConfigError(f"log_dir {folder} is not a folder", hint="give a folder for the runs' logs")
    if folder is not None and not folder.exists() and not folder.parent.is_dir():
        raise ConfigError(f"log_dir {folder}: its parent folder {folder.parent} does not exist",
                          hint="create it, or give another log_dir")
    if path is not None:
        if path.suffix != ".mcap":
            raise ConfigError(f"log_path {path} must end in .mcap", hint=f"e.g. log_path={path.with_suffix('.mcap')}")
        if path.is_dir():
            raise ConfigError(f"log_path {path} is a folder", hint="give log_dir for a folder")
        if not path.parent.is_dir():
            raise ConfigError(f"log_path {path}: its folder {path.parent} does not exist", hint="create it or choose another path")
    return folder, path
