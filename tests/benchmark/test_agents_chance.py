"""Agents that cannot learn the task stay near its chance level (real MuJoCo, a Neo4j for the
run lease): ``shuffled`` (the thesis's engines, rewards not tied to the task) and ``random``."""

from __future__ import annotations

from mhbp.benchmark.agents import benchmark_config
from mhbp.run.record import record
from mhbp.tasks.measure import episode_scores, time_on_task
from recorders.events import FeedbackGiven, TaskChecked
from recorders.reader import read_events


def _events(tmp_path, driver, settings, run_id, agent: str, episodes: int, seed: int) -> list:
    out = tmp_path / f"{agent}.mcap"
    record(benchmark_config("arm-over-head", agent, episodes / 3), seed, out=out, driver=driver,
           database=settings.database, run_id=run_id, graph="none")
    return read_events(out)[0]


def test_shuffled_rewards_are_not_tied_to_the_task_and_it_stays_near_chance(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    events = _events(tmp_path, neo4j_driver, neo4j_settings, run_id, "shuffled", 10, 1)
    checks = [e for e in events if isinstance(e, TaskChecked)]
    rewarded = [c for c in checks if c.reward > 0]
    assert len(checks) == 200 and 70 <= len(rewarded) <= 130, "about half of the checks reward"
    assert sum(not c.holds for c in rewarded) > 0, "rewards come whether the task holds or not"
    assert sum(isinstance(e, FeedbackGiven) and e.source == "task" for e in events) == len(rewarded)
    # measured: 0.0 on seed 1 (the random walker's chance level is about 0.1)
    assert time_on_task(episode_scores(events)) <= 0.45


def test_random_babbling_stays_near_chance(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    events = _events(tmp_path, neo4j_driver, neo4j_settings, run_id, "random", 10, 1)
    scores = episode_scores(events)
    assert len(scores) >= 9, "(a babble running past the end may take the last check)"
    # measured: 0.26 on seed 1 (its absolute moves jump further than the walker's steps)
    assert time_on_task(scores) <= 0.45
    assert any(e.engine == "babbling" for e in events if hasattr(e, "engine")), "it babbles"
