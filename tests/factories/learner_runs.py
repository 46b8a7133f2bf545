"""Run configs of one extra engine alone on an episodic task, as the learning benchmark's engine
agents run (the right arm's six joints to move and perceive, ``function_0007`` keeping and
perceiving positions, no tutor but the task's rewards, babbling, brainstorm and the Decision
Engine off, ticks every 0.5 s). Used by the learners' tests and ``bench/learners.py``."""

from __future__ import annotations

import tempfile
from pathlib import Path

from mhbp.config.model import RunConfig
from mhbp.run.record import resolve_config
from mhbp.tasks.poses import RIGHT_ARM

TEMPLATE = """
extends = "experiment-11"
description = "{engine} alone on the {task} task"
[run]
joint_state_hz = 1.0
[micro_actions]
out_motors = {arm!r}
in_motors = {arm!r}
f0007_keeps_position = true
f0007_perceives = true
[pain]
recorded = {distractor}
painless_reward = {painless}
[tutor]
kind = "none"
[task]
kind = "{task}"
probability = {probability}
[babbling]
enabled = false
[brainstorm]
enabled = false
[decision]
enabled = false
[engines]
extra = ["{engine}"]
interval_seconds = 0.5
"""


def engine_task_config(engine: str, seconds: float, task: str = "arm-over-head") -> RunConfig:
    """``engine`` alone on ``task`` for ``seconds`` of simulation (the distractor adds pain −0.5,
    painless +0.5 and reward probability 0.5)."""
    distractor = task == "arm-over-head-distractor"
    text = TEMPLATE.format(engine=engine, task=task, arm=list(RIGHT_ARM), distractor=str(distractor).lower(),
                           painless=0.5 if distractor else 0.0, probability=0.5 if distractor else 1.0)
    with tempfile.TemporaryDirectory(prefix="learner-run-") as folder:
        path = Path(folder) / f"{engine}-{task}.toml"
        path.write_text(text)
        return resolve_config(str(path), sim_seconds=seconds, memory="inproc")
