"""A task run end to end (real MuJoCo, real Neo4j): the loop's ``task`` timer, what a learner's
``on_event`` hook sees, the task's rewards in the graph, and a byte-identical replay."""

from __future__ import annotations

import dataclasses

from mhbp.config.model import TaskSection
from mhbp.registry import ENGINES
from mhbp.replay.run import replay
from mhbp.run.record import record, resolve_config
from mhbp.tasks.measure import episode_scores
from projections.fingerprint import graph_drop, graph_stats
from recorders.events import EpisodeStarted, FeedbackGiven, JointStates, PerceptionRecorded, TaskChecked
from recorders.reader import read_events
from tests.harness import run

NS = 1_000_000_000


class _ProbeLearner:
    """A test learner: remembers every event its hook is given (and acts never)."""

    name = "probe-learner-test"
    seen: list = []

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        type(self).seen = []

    def on_event(self, index: int, event) -> None:
        type(self).seen.append((index, event))

    def tick(self, now_ns: int) -> list:
        return []


if _ProbeLearner.name not in ENGINES:
    ENGINES.register(_ProbeLearner.name, _ProbeLearner)


def _task_config(kind: str, seconds: float, extra: tuple[str, ...] = ()):
    config = resolve_config("experiment-11", sim_seconds=seconds, tutor="none")
    return dataclasses.replace(config, task=TaskSection(kind=kind),
                               engines=dataclasses.replace(config.engines, extra=extra))


def test_a_task_run_resets_checks_rewards_and_replays_identically(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    out = tmp_path / "task.mcap"
    db = neo4j_settings.database
    result = record(_task_config("arm-over-head", 41.0, (_ProbeLearner.name,)), 3, out=out, driver=neo4j_driver,
                    database=db, run_id=run_id)
    try:
        events, status = read_events(out)
        assert status.complete and result.header.config["task"]["kind"] == "arm-over-head"
        starts = [e for e in events if isinstance(e, EpisodeStarted)]
        assert [(e.episode, e.t_ns) for e in starts] == [(0, 0), (1, 20 * NS), (2, 40 * NS)]
        assert events[1] == starts[0], "the task timer fires first: episode 0 right after the header"
        for start in starts:  # the joint states logged at the reset's instant measure the pose
            joints = next(e for e in events if isinstance(e, JointStates) and e.t_ns == start.t_ns)
            assert {m: joints.positions[m] for m in start.positions} == start.positions
        checks = [e for e in events if isinstance(e, TaskChecked)]
        assert len(checks) == 40 and [s.episode for s in episode_scores(events)] == [0, 1]
        assert checks[-1].t_ns == 40 * NS, "episode 1's last check comes before episode 2 starts at 40 s"
        task_rewards = [e for e in events if isinstance(e, FeedbackGiven) and e.source == "task"]
        assert len(task_rewards) == sum(c.reward > 0 for c in checks)
        assert all(c.reward in (0.0, 10.0) and (c.reward > 0) == c.holds for c in checks)

        seen = _ProbeLearner.seen
        assert [i for i, _ in seen] == list(range(len(events) - 1)), "the hook sees every event but RunEnded"
        assert [e for _, e in seen] == events[:-1], "… in log order, with the log's indices"

        labels, _ = graph_stats(neo4j_driver, db, run_id)
        rewards = sum(isinstance(e, FeedbackGiven) for e in events)
        assert labels.get("Reward", 0) == rewards, "every task reward is a Reward node like any other"

        again = replay(out, driver=neo4j_driver, database=db)
        assert again.ok and again.difference is None and again.compared == len(events)
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, run_id)


def test_a_reach_run_replays_through_the_cli(tmp_path, neo4j_driver, neo4j_settings, neo4j_env, run_id) -> None:
    out = tmp_path / "reach.mcap"
    record(_task_config("reach", 21.0), 5, out=out, driver=neo4j_driver, database=neo4j_settings.database,
           run_id=run_id, graph="none")
    try:
        events, _ = read_events(out)
        targets = [e for e in events if isinstance(e, PerceptionRecorded) and e.source == "task"]
        starts = [e for e in events if isinstance(e, EpisodeStarted)]
        assert len(starts) == 2 and [t.value for t in targets] == [v for s in starts for v in s.target]
        done = run("replay", "-q", out, env=neo4j_env)
        assert done.code == 0, done.err
        assert "match" in done.out
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, run_id)
