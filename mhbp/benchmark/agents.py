"""The learning benchmark's agents as config presets: :data:`AGENTS` and :func:`benchmark_config`.

An agent is experiment 11's resolved config with a few overrides (:class:`AgentPreset`). Every
agent shares the base: the right arm's six joints as ``out`` and ``in`` motors, ``function_0007``
keeping and perceiving the position it set, no tutor (the task rewards), joint states at 1 Hz,
and the task of the benchmark (``[task]``). Engine agents (``oracle``, ``random-walk``,
``qtable``, ``mfec``, ``graph`` and the tuned variants) switch babbling, brainstorm and the
Decision Engine off and run as the one extra engine, ticking every 0.5 s.

The level field: every agent perceives the six right-arm joints and whatever the task perceives,
and acts through the same micro-actions; no preset picks joints or bins for a task. The
hand-tuned learners of earlier benchmarks stay as separately named agents, reported apart:
``qtable-tuned`` (only RArmShx binned 6 and RArmElx binned 4 in its state, the four shoulder and
elbow joints as its actions) and ``mfec-tuned`` (the four shoulder and elbow joints), both chosen
knowing which joints lift the hand (``tests/benchmark/test_level_field.py`` holds every other
preset to the level field). ``random`` babbles only; ``thesis`` is experiment
11's engines on the task; ``control`` the same with memory made useless (no similar state is ever
found); ``shuffled`` the same as ``thesis`` with rewards not tied to the task.

The tasks: ``arm-over-head`` (no pain Rewards, no painless rewards: the task's reward only),
``arm-over-head-distractor`` (pain recorded at -0.5, painless moves +0.5, the task rewards with
probability 0.5) and ``reach``.

A run lasts ``60 * minutes`` simulated seconds plus one physics step, so the check at the last
instant (the last episode's last check) is made and a run of whole episodes scores all of them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from mhbp.config.engine_tables import SCALARS, settings_tables
from mhbp.config.experiments import load_config
from mhbp.config.model import RunConfig
from mhbp.config.schema import check_section
from mhbp.errors import ConfigError, did_you_mean
from mhbp.tasks.poses import RIGHT_ARM

BASE_EXPERIMENT = "experiment-11"
"""The experiment every agent's config starts from."""

ENGINE_AGENTS = ("oracle", "random-walk", "qtable", "mfec", "graph", "qtable-tuned", "mfec-tuned")
"""Agents that are one extra engine (``engines.extra = [engine]``) with the thesis's engines off."""
TUNED_SUFFIX = "-tuned"
"""Agents whose name ends so carry settings picked for the task (off the level field), reported apart."""


@dataclass(frozen=True)
class AgentPreset:
    """One agent of the benchmark: its name, what it is, and its config overrides (section → key → value)."""

    name: str
    summary: str
    overrides: dict[str, dict[str, Any]]


COMMON: dict[str, dict[str, Any]] = {
    "micro_actions": {"out_motors": list(RIGHT_ARM), "in_motors": list(RIGHT_ARM),
                      "f0007_keeps_position": True, "f0007_perceives": True},
    "tutor": {"kind": "none"},
    "run": {"joint_state_hz": 1.0},
}
"""What every agent shares (the task and the run length come from :func:`benchmark_config`)."""

TASKS: dict[str, dict[str, dict[str, Any]]] = {
    "arm-over-head": {"task": {"kind": "arm-over-head"},
                      "pain": {"recorded": False, "painless_reward": 0.0}},
    "arm-over-head-distractor": {"task": {"kind": "arm-over-head-distractor", "probability": 0.5},
                                 "pain": {"recorded": True, "penalty": -0.5, "painless_reward": 0.5}},
    "reach": {"task": {"kind": "reach"}, "pain": {"recorded": False, "painless_reward": 0.0}},
}
"""Each task's own overrides."""


def _engine_agent(name: str, summary: str, engine: str | None = None,
                  settings: dict[str, Any] | None = None) -> AgentPreset:
    engines: dict[str, Any] = {"extra": [engine or name], "interval_seconds": 0.5}
    if settings:
        engines[engine or name] = settings
    return AgentPreset(name, summary, {
        "babbling": {"enabled": False}, "brainstorm": {"enabled": False}, "decision": {"enabled": False},
        "engines": engines,
    })


AGENTS: dict[str, AgentPreset] = {
    p.name: p
    for p in (
        _engine_agent("oracle", "scripted raise-the-arm (reads the body's sites): the ceiling"),
        _engine_agent("random-walk", "moves one random right-arm joint by ±0.4 rad every 0.5 s: chance level"),
        AgentPreset("random", "the thesis's babbling of the right arm only (no decision, no brainstorm)", {
            "babbling": {"enabled": True, "interval_seconds": 1.0, "own_timer": True},
            "brainstorm": {"enabled": False}, "decision": {"enabled": False},
        }),
        AgentPreset("thesis", "experiment 11's engines (babbling, brainstorm, Decision Engine) on the task", {}),
        AgentPreset("control", "thesis with memory made useless (similarity threshold 0: no similar state)", {
            "decision": {"similarity_threshold": 0.0},
        }),
        AgentPreset("shuffled", "thesis with rewards at the same rate but not tied to the task", {
            "task": {"rewards": "shuffled"},
        }),
        _engine_agent("qtable", "tabular Q-learning over the six right-arm joints, 3 bins each"),
        _engine_agent("mfec", "model-free episodic control (kNN over the six normalised right-arm joints)"),
        _engine_agent("graph", "the improved mHBP engine: goals per perceived context from the episode graph, "
                               "jumps to explore, approach and recover"),
        _engine_agent("qtable-tuned", "qtable hand-tuned for arm-over-head: RArmShx (6 bins) and RArmElx (4) in its "
                                      "state, the shoulder and elbow joints as actions", "qtable",
                      {"joints": list(RIGHT_ARM[:4]), "bins": [1, 6, 1, 4]}),
        _engine_agent("mfec-tuned", "mfec hand-tuned: the shoulder and elbow joints only", "mfec",
                      {"joints": list(RIGHT_ARM[:4])}),
    )
}
"""Every agent of the benchmark by name."""

RL_AGENTS = ("ppo", "dqn")
"""Deep-RL baselines: Stable-Baselines3 trained through the Gymnasium environment (:mod:`mhbp.gym.sb3`;
``pip install 'mhbp[rl]'``). They run only when ``--agents`` names them."""
AGENTS.update({name: _engine_agent(name, f"Stable-Baselines3 {name.upper()} trained through the Gymnasium environment (mhbp.gym)")
               for name in RL_AGENTS})


def _known(kind: str, name: str, known: dict[str, Any]) -> None:
    if name not in known:
        raise ConfigError(f"unknown {kind} '{name}'{did_you_mean(name, known)}; known: {', '.join(known)}")


def _merge(*layers: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for layer in layers:
        for section, values in layer.items():
            out.setdefault(section, {}).update(values)
    return out


def benchmark_config(task: str, agent: str, minutes: float) -> RunConfig:
    """The config of one benchmark run: ``agent`` on ``task`` for ``minutes`` simulated minutes.

    Unknown names get "did you mean". The experiment name is ``<task>-<agent>`` (it heads the run id)."""
    _known("task", task, TASKS)
    _known("agent", agent, AGENTS)
    if isinstance(minutes, bool) or not isinstance(minutes, (int, float)) or not 0 < minutes <= 1440:
        raise ConfigError(f"minutes = {minutes!r} must be a number of simulated minutes in (0, 1440]")
    preset = AGENTS[agent]
    base = load_config(BASE_EXPERIMENT)
    layers = _merge(COMMON, TASKS[task], preset.overrides,
                    {"run": {"sim_seconds": 60.0 * minutes + base.run.timestep}})
    config = base
    where = f"agent '{agent}' on task '{task}'"
    for section, values in layers.items():
        checked = check_section(where, section, values)
        current = getattr(config, section)
        if section == "engines":  # the scalars, and the engines' own tables checked by their Config
            scalars = {k: v for k, v in checked.items() if k in SCALARS}
            tables = {**dict(current.tables), **{k: v for k, v in checked.items() if k not in SCALARS}}
            extra = scalars.get("extra", current.extra)
            engines = dataclasses.replace(current, **scalars, tables=settings_tables(where, {"extra": extra, **tables}))
            config = dataclasses.replace(config, engines=engines)
            continue
        config = dataclasses.replace(config, **{section: dataclasses.replace(current, **checked)})
    return dataclasses.replace(config, experiment=f"{task}-{agent}", description=preset.summary, thesis_result="")
