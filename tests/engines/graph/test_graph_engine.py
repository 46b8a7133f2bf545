"""The graph engine on the real body (MuJoCo), the real Neo4j and the arm-over-head task: the same
log whichever memory serves it, a run replays byte-identically, it acts only through right-arm
moves and perceptions, and it learns the task (time on task late in a run well above early and
above the random walker's chance level)."""

from __future__ import annotations

from pathlib import Path

import pytest

from mhbp.benchmark.agents import benchmark_config
from mhbp.config.experiments import load_config
from mhbp.registry import ENGINES
from mhbp.errors import ConfigError
from mhbp.replay.run import replay
from mhbp.run.options import override
from mhbp.run.record import record
from mhbp.tasks.measure import episode_scores
from mhbp.tasks.poses import RIGHT_ARM
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, MacroActionCreated, StateCreated
from recorders.reader import read_events
from tests.factories.learner_runs import engine_task_config

ARM = list(RIGHT_ARM)

def task_config(tmp_path: Path, seconds: float, memory: str = "inproc", task: str = "arm-over-head"):
    """The graph engine alone on ``task``, as the benchmark's engine agents run."""
    return override(engine_task_config("graph", seconds, task), memory=memory)


def test_graph_is_a_registered_engine() -> None:
    cls = ENGINES.get("graph")
    assert cls.name == "graph" and cls.Config().pain_weight * -0.5 < -1.0


@pytest.mark.parametrize("task", ["arm-over-head", "arm-over-head-distractor"])
def test_inproc_and_neo4j_memories_give_identical_logs(task, tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    db = neo4j_settings.database
    logs = {}
    for memory in ("inproc", "neo4j"):
        out = tmp_path / f"{memory}.mcap"
        try:
            record(task_config(tmp_path, 90.0, memory, task), 1, out=out, driver=neo4j_driver, database=db, run_id=run_id,
                   handle_sigint=False)
        finally:
            graph_drop(neo4j_driver, db, run_id)
        logs[memory] = out.read_bytes()
    events, status = read_events(tmp_path / "inproc.mcap")
    assert status.complete
    made = [e for e in events if isinstance(e, MacroActionCreated)]
    assert made and all(e.engine == "graph" for e in made)
    rewards = [e for e in events if isinstance(e, FeedbackGiven) and e.source == "task"]
    assert rewards, "the run earned no task reward, so the comparison would not see learning"
    if task == "arm-over-head-distractor":  # every reward category goes through both memories
        assert {"pain", "painless"} <= {e.source for e in events if isinstance(e, FeedbackGiven)}
    assert logs["inproc"] == logs["neo4j"]


def test_a_graph_run_replays_byte_identically_and_acts_only_on_the_right_arm(tmp_path, neo4j_driver, neo4j_settings,
                                                                             run_id) -> None:
    out = tmp_path / "graph.mcap"
    db = neo4j_settings.database
    try:
        record(task_config(tmp_path, 30.0), 5, out=out, driver=neo4j_driver, database=db, run_id=run_id,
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


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_graph_learns_arm_over_head_in_ten_minutes(tmp_path) -> None:
    """Late time on task (minutes 7-10) above the first two episodes' (where it still searches for
    the first reward) and far above the random walker's chance level (at most about 45%), for at
    least 2 of 3 seeds."""
    learnt = []
    for seed in (1, 2, 3):
        out = tmp_path / f"learn-{seed}.mcap"
        record(task_config(tmp_path, 600.0), seed, out=out, graph="none", handle_sigint=False)
        events, status = read_events(out)
        assert status.complete
        scores = episode_scores(events)
        assert len(scores) >= 29, "a 600 s run holds 30 episodes of 20 s"
        early = [s.time_on_task for s in scores[:2]]
        late = [s.time_on_task for s in scores if s.start_ns >= 420 * 10**9]
        early_mean, late_mean = sum(early) / len(early), sum(late) / len(late)
        learnt.append((round(early_mean, 2), round(late_mean, 2)))
    assert sum(late >= 0.75 and late - early >= 0.05 for early, late in learnt) >= 2, learnt


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_graph_learns_reach_late_beats_early(tmp_path) -> None:
    """The goal-conditioned task: the benchmark's graph agent on ``reach`` for 6 simulated minutes;
    its time on task in minutes 4-6 (a goal per perceived target found and approached after each
    reset) beats minutes 0-2 (still jumping to find the first rewards) by at least 0.2 on at least
    2 of 3 seeds."""
    learnt = []
    for seed in (0, 1, 2):
        out = tmp_path / f"reach-{seed}.mcap"
        record(benchmark_config("reach", "graph", 6.0), seed, out=out, graph="none", handle_sigint=False)
        events, status = read_events(out)
        assert status.complete
        scores = episode_scores(events)
        assert len(scores) == 18, "6 minutes hold 18 episodes of 20 s"
        early = [s.time_on_task for s in scores if s.start_ns < 120 * 10**9]
        late = [s.time_on_task for s in scores if s.start_ns >= 240 * 10**9]
        learnt.append((round(sum(early) / len(early), 2), round(sum(late) / len(late), 2)))
    assert sum(late - early >= 0.2 for early, late in learnt) >= 2, learnt
