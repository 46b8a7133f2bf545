"""The learners on the real body and the real task (real MuJoCo; real Neo4j for the live graph and
the replay's scratch graph): a short run replays byte-identically and acts only as the learners
may; over ~5 simulated minutes of ``arm-over-head`` each one's time on task rises (slow)."""

from __future__ import annotations

import numpy as np
import pytest

from mhbp.benchmark.agents import benchmark_config
from mhbp.replay.run import replay
from mhbp.run.record import record
from mhbp.tasks.measure import episode_scores
from mhbp.tasks.poses import RIGHT_ARM
from recorders.events import MacroActionCreated, PerceptionRecorded
from recorders.reader import read_events

LEARNERS = ("qtable", "mfec")


@pytest.mark.parametrize("engine", LEARNERS)
def test_a_short_run_replays_byte_identically_and_moves_only_the_right_arm(engine, tmp_path, neo4j_driver,
                                                                           neo4j_settings, cleanup) -> None:
    db = neo4j_settings.database
    config = benchmark_config("arm-over-head", engine, minutes=0.75)
    blobs = []
    for attempt in ("a", "b"):
        out = tmp_path / f"{attempt}.mcap"
        result = record(config, 4, out=out, driver=neo4j_driver, database=db, handle_sigint=False)
        cleanup.append(result.header.run_id)
        blobs.append(out.read_bytes())
    assert len(blobs[0]) > 1000 and blobs[0] == blobs[1]

    out = tmp_path / "a.mcap"
    events, status = read_events(out)
    assert status.complete
    made = [e for e in events if isinstance(e, MacroActionCreated)]
    assert made and {e.engine for e in made} == {engine}
    for action in made:  # one relative move, then readings of other joints
        first, *rest = action.calls
        assert first.function == "function_0007" and first.params["motor"] in RIGHT_ARM
        assert all(c.function == "function_0005" and c.params["motor"] in RIGHT_ARM for c in rest)
        assert len({c.params["motor"] for c in action.calls}) == len(action.calls)
    assert len(made) > 70, "nearly every 0.5 s tick makes one"
    moved = [e for e in made if e.calls[0].params["delta"] != 0.0]
    assert len(moved) > 30 and {e.calls[0].params["motor"] for e in moved} <= set(RIGHT_ARM)
    mine = {e.action_id for e in made}
    assert all(e.action_id in mine for e in events if isinstance(e, PerceptionRecorded) and e.source == "motor")

    again = replay(out, driver=neo4j_driver, database=db)
    assert again.difference is None and again.compared == len(events)


@pytest.mark.slow
@pytest.mark.parametrize("engine", LEARNERS)
def test_time_on_task_rises_over_five_simulated_minutes(engine, tmp_path, neo4j_driver, neo4j_settings) -> None:
    """For at least 2 of 3 seeds the last 5 episodes hold the task longer than the first 5."""
    config = benchmark_config("arm-over-head", engine, minutes=5.0)
    rises = []
    for seed in (1, 2, 3):
        out = tmp_path / f"{seed}.mcap"
        record(config, seed, out=out, driver=neo4j_driver, database=neo4j_settings.database, graph="none",
               handle_sigint=False)
        events, _ = read_events(out)
        scores = [s.time_on_task for s in episode_scores(events)]
        assert len(scores) >= 14
        rises.append(float(np.mean(scores[-5:]) - np.mean(scores[:5])))
    assert sum(r > 0 for r in rises) >= 2, rises
