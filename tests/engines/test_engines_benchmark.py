"""The benchmark's scripted engines on the real body (MuJoCo, a Neo4j for the run lease): the
oracle is the ceiling, the random walker the chance level; both act only through micro-actions."""

from __future__ import annotations

from mhbp.benchmark.agents import benchmark_config
from mhbp.run.record import record
from mhbp.tasks.measure import episode_scores, time_on_task
from mhbp.tasks.poses import RIGHT_ARM
from recorders.events import FeedbackGiven, MacroActionCreated, MicroActionExecuted, TaskChecked
from recorders.reader import read_events

NS = 1_000_000_000


def _run(tmp_path, driver, settings, run_id, agent: str, episodes: int, seed: int, task: str = "arm-over-head"):
    out = tmp_path / f"{agent}.mcap"
    record(benchmark_config(task, agent, episodes / 3), seed, out=out, driver=driver, database=settings.database,
           run_id=run_id, graph="none")
    events, status = read_events(out)
    assert status.complete
    return events


def test_the_oracle_holds_the_arm_over_the_head(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    events = _run(tmp_path, neo4j_driver, neo4j_settings, run_id, "oracle", 5, 1)
    scores = episode_scores(events)
    assert len(scores) == 5
    assert time_on_task(scores) >= 0.95, [s.time_on_task for s in scores]
    assert all(s.first_success_s == 1.0 for s in scores), "held from the first check of every episode"
    actions = [e for e in events if isinstance(e, MacroActionCreated)]
    assert actions and {a.engine for a in actions} == {"oracle"}
    assert {c.function for a in actions for c in a.calls} == {"function_0002"}, "only micro-actions"
    assert len(actions) <= 2 * len(scores), "it acts after a reset, not every tick"


def test_the_oracle_reaches_the_perceived_target(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    scores = episode_scores(_run(tmp_path, neo4j_driver, neo4j_settings, run_id, "oracle", 4, 2, task="reach"))
    assert len(scores) == 4 and time_on_task(scores) >= 0.9, [s.time_on_task for s in scores]


def test_the_random_walker_stays_at_its_chance_level(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    events = _run(tmp_path, neo4j_driver, neo4j_settings, run_id, "random-walk", 10, 2)
    scores = episode_scores(events)
    # measured: 0.055, 0.14, 0.12 on seeds 1, 2, 3 (10 episodes each): the low poses start far below
    assert len(scores) == 10 and 0.02 <= time_on_task(scores) <= 0.3, time_on_task(scores)
    assert any(s.held for s in scores), "the walker reaches the goal now and then"
    actions = [e for e in events if isinstance(e, MacroActionCreated)]
    assert [a.t_ns for a in actions] == [k * NS // 2 for k in range(1, len(actions) + 1)], "one move every 0.5 s"
    assert all(len(a.calls) == 1 and a.calls[0].function == "function_0007" and a.calls[0].params["motor"] in RIGHT_ARM
               and abs(a.calls[0].params["delta"]) == 0.4 for a in actions)
    moved = {e.joint for e in events if isinstance(e, MicroActionExecuted)}
    assert moved == set(RIGHT_ARM), "every right-arm joint is walked"


def test_the_distractor_rewards_half_the_held_checks_and_every_painless_move(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    events = _run(tmp_path, neo4j_driver, neo4j_settings, run_id, "oracle", 3, 4, task="arm-over-head-distractor")
    checks = [e for e in events if isinstance(e, TaskChecked)]
    held = [c for c in checks if c.holds]
    assert len(checks) == 60 and len(held) >= 57
    rewarded = [c for c in checks if c.reward > 0]
    assert 15 <= len(rewarded) <= 45 and all(c.holds and c.reward == 10.0 for c in rewarded), "probability 0.5"
    moves = [e for e in events if isinstance(e, MicroActionExecuted) and e.joint is not None]
    painless = [e for e in events if isinstance(e, FeedbackGiven) and e.source == "painless"]
    assert moves and len(painless) == sum(not m.pain for m in moves) and all(p.value == 0.5 for p in painless)
