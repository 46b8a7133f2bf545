"""The graph engine on the real body (MuJoCo) and the real Neo4j: the same log whichever memory
serves it, a run replays byte-identically, and it acts only through relative right-arm moves and
perceptions."""

from __future__ import annotations

from pathlib import Path

import pytest

from mhbp.config.experiments import load_config
from mhbp.engines.registry import ENGINES
from mhbp.errors import ConfigError
from mhbp.replay.run import replay
from mhbp.run.record import record, resolve_config
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, MacroActionCreated, StateCreated
from recorders.reader import read_events

ARM = ["RArmUsy", "RArmShx", "RArmEly", "RArmElx", "RArmUwy", "RArmMwx"]

PROXY = f"""
extends = "experiment-11"
description = "graph engine on the right arm, the scripted tutor rewarding the arm over the head"
[run]
joint_state_hz = 1.0
[micro_actions]
out_motors = {ARM!r}
in_motors = {ARM!r}
f0007_keeps_position = true
f0007_perceives = true
[tutor]
kind = "scripted"
task = "right_hand_above_head"
probability = 1.0
reward = 10.0
[babbling]
enabled = false
[brainstorm]
enabled = false
[decision]
enabled = false
[engines]
extra = ["graph"]
interval_seconds = 0.5
[engines.graph]
epsilon_start = 0.5
"""


def proxy_config(tmp_path: Path, seconds: float, memory: str = "inproc"):
    path = tmp_path / "graph-proxy.toml"
    path.write_text(PROXY)
    return resolve_config(str(path), sim_seconds=seconds, memory=memory)


def test_graph_is_a_registered_engine() -> None:
    cls = ENGINES.get("graph")
    assert cls.name == "graph" and cls.Config().pain_weight * -0.5 < -1.0


def test_inproc_and_neo4j_memories_give_identical_logs(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    db = neo4j_settings.database
    logs = {}
    for memory in ("inproc", "neo4j"):
        out = tmp_path / f"{memory}.mcap"
        try:
            record(proxy_config(tmp_path, 40.0, memory), 3, out=out, driver=neo4j_driver, database=db, run_id=run_id,
                   handle_sigint=False)
        finally:
            graph_drop(neo4j_driver, db, run_id)
        logs[memory] = out.read_bytes()
    events, status = read_events(tmp_path / "inproc.mcap")
    assert status.complete
    made = [e for e in events if isinstance(e, MacroActionCreated)]
    assert made and all(e.engine == "graph" for e in made)
    rewards = [e for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"]
    assert rewards, "the run earned no task reward, so the comparison would not see learning"
    assert logs["inproc"] == logs["neo4j"]


def test_a_graph_run_replays_byte_identically_and_acts_only_on_the_right_arm(tmp_path, neo4j_driver, neo4j_settings,
                                                                             run_id) -> None:
    out = tmp_path / "graph.mcap"
    db = neo4j_settings.database
    try:
        record(proxy_config(tmp_path, 30.0), 5, out=out, driver=neo4j_driver, database=db, run_id=run_id,
               handle_sigint=False)
    finally:
        graph_drop(neo4j_driver, db, run_id)
    result = replay(out, driver=neo4j_driver, database=db)
    assert result.ok, result.difference
    events, _ = read_events(out)
    calls = [c for e in events if isinstance(e, MacroActionCreated) for c in e.calls]
    assert {c.function for c in calls} <= {"function_0005", "function_0007"}
    assert {c.params["motor"] for c in calls} <= set(ARM)
    assert {c.function for c in calls} == {"function_0005", "function_0007"}
    states = [e for e in events if isinstance(e, StateCreated)]
    assert len(states) > 20 and set(states[-1].values) == set(ARM), "a State holds the six right-arm readings"


def test_bad_graph_settings_are_one_clear_line(tmp_path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('extends = "baseline"\n[engines]\nextra = ["graph"]\n[engines.graph]\nradius = 0\n')
    with pytest.raises(ConfigError, match=r"\[engines.graph\] radius = 0 is out of range"):
        load_config(str(path))
    path.write_text('extends = "baseline"\n[engines]\nextra = ["graph"]\n[engines.graph]\nepsilon_flor = 0.1\n')
    with pytest.raises(ConfigError, match="did you mean 'epsilon_floor'"):
        load_config(str(path))
