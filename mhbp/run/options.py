"""The checks on what ``mhbp record`` is asked for: the config with its overrides, the seed, the run id, the output."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from mhbp.config.experiments import load_config
from mhbp.config.fields import field_ranges
from mhbp.config.model import RunConfig, RunSection
from mhbp.engines.memory import check_kind
from mhbp.errors import ConfigError, did_you_mean
from mhbp.ids import run_id_problem
from mhbp.outputs import log_partial
from recorders.events import MAX_INT

TUTOR_KINDS = ("scripted", "human", "none")
GRAPH_MODES = ("live", "after", "none")
"""``mhbp record --graph``: build the Neo4j graph during the run, after it, or not at all."""
MAX_SEED = MAX_INT
"""The largest seed a run header can hold (an event's integers are 64-bit signed)."""


def resolve_config(
    target: str,
    *,
    sim_seconds: float | None = None,
    tutor: str | None = None,
    body: str | None = None,
    memory: str | None = None,
) -> RunConfig:
    """The run config of ``target`` (experiment name or TOML path) with the command-line overrides."""
    return override(load_config(target), sim_seconds=sim_seconds, tutor=tutor, body=body, memory=memory)


def override(config: RunConfig, *, sim_seconds: float | None = None, tutor: str | None = None, body: str | None = None,
             memory: str | None = None) -> RunConfig:
    """``config`` with ``run.sim_seconds``, ``tutor.kind``, ``body.path`` and ``decision.memory`` replaced when given."""
    if sim_seconds is not None:
        allowed = field_ranges(RunSection)["sim_seconds"]
        if isinstance(sim_seconds, bool) or not isinstance(sim_seconds, (int, float)) or not (
            math.isfinite(sim_seconds) and sim_seconds in allowed
        ):
            raise ConfigError(f"--sim-seconds {sim_seconds!r} must be a number of simulated seconds in {allowed}")
        config = dataclasses.replace(config, run=dataclasses.replace(config.run, sim_seconds=float(sim_seconds)))
    if tutor is not None:
        if tutor not in TUTOR_KINDS:
            raise ConfigError(f"--tutor {tutor!r} is not a tutor kind{did_you_mean(tutor, TUTOR_KINDS)}; use one of {', '.join(TUTOR_KINDS)}")
        config = dataclasses.replace(config, tutor=dataclasses.replace(config.tutor, kind=tutor))
    if body is not None:
        config = dataclasses.replace(config, body=dataclasses.replace(config.body, path=str(body)))
    if memory is not None:
        check_kind(memory, "--memory")
        config = dataclasses.replace(config, decision=dataclasses.replace(config.decision, memory=memory))
    if config.tutor.kind not in TUTOR_KINDS:
        raise ConfigError(f"tutor.kind = {config.tutor.kind!r} is not one of {', '.join(TUTOR_KINDS)}")
    return config


def check_seed(seed: object, option: str = "--seed") -> int:
    """A seed is a whole number from 0 to :data:`MAX_SEED` (what the run header can hold)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"{option} {seed!r} must be a non-negative whole number")
    if seed > MAX_SEED:
        raise ConfigError(f"{option} {seed} is too large: a run header holds seeds from 0 to {MAX_SEED} (2**63 - 1)",
                          hint="use a smaller seed")
    return seed


def check_run_id(run_id: str) -> None:
    """A chosen run id follows :func:`mhbp.ids.run_id_problem` (it names files and graph keys)."""
    problem = run_id_problem(run_id)
    if problem is not None:
        raise ConfigError(f"run id {run_id!r} is not usable: {problem}", hint="e.g. my-run-1")


def partial_path(out: Path) -> Path:
    """Where the log is written until the run ends cleanly (:func:`mhbp.outputs.log_partial`)."""
    return log_partial(out)


def check_graph_mode(config: RunConfig, graph: str) -> None:
    """``graph`` is a graph mode, and one the run's engines can live with (the ``neo4j`` memory
    reads the graph during the run, so it needs ``live``)."""
    if graph not in GRAPH_MODES:
        raise ConfigError(
            f"--graph {graph!r} is not a graph mode{did_you_mean(graph, GRAPH_MODES)}; use one of {', '.join(GRAPH_MODES)}"
        )
    memory = getattr(config.decision, "memory", "neo4j")
    if graph != "live" and config.decision.enabled and memory == "neo4j":
        raise ConfigError(
            f"--graph {graph} leaves the graph empty during the run, but the Decision Engine's memory "
            f"'{memory}' reads it every cycle",
            hint="use --graph live, or the in-process memory (--memory inproc)",
        )
