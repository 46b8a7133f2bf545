"""Reproducibility (issue 7, CI): every shipped log replays exactly; the same seed records the same
bytes; the offline projection, the live graph and the replay's scratch graph have one fingerprint.

Real Neo4j and real MuJoCo throughout. If behaviour changes on purpose, re-record the shipped
logs with ``mhbp ship-logs`` and these tests hold again."""

from __future__ import annotations

import pytest

from mhbp.run.record import record, resolve_config
from projections.project import project_events_as
from mhbp.run.graph_sink import graph_sink
from mhbp.replay.run import replay, scratch_run_id
from mhbp.replay.shipped import SEED, SHIPPED, shipped_path
from projections.fingerprint import graph_fingerprint
from recorders.events import RunEnded
from recorders.reader import open_log, read_events



@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_log_replays_exactly(name, neo4j_driver, neo4j_settings) -> None:
    path = shipped_path(name)
    assert path.is_file(), f"{path} is missing: run 'mhbp ship-logs --only {name}'"
    reader = open_log(path)
    header, status = reader.header, reader.status()
    assert status.complete and status.ended == "completed"
    assert (header.experiment, header.seed) == (name, SEED)
    assert header.config["run"]["sim_seconds"] == SHIPPED[name]
    assert header.config["tutor"]["kind"] == "scripted"
    result = replay(path, driver=neo4j_driver, database=neo4j_settings.database)
    assert result.difference is None, f"{name}: {result.difference.describe()}"
    assert result.compared == result.logged == status.count
    assert isinstance(result.events[-1], RunEnded)


@pytest.mark.parametrize("name", ["experiment-05", "experiment-09", "experiment-11"])
def test_same_seed_records_identical_bytes(name, tmp_path, neo4j_driver, neo4j_settings, cleanup) -> None:
    config = resolve_config(name, sim_seconds=4, tutor="scripted")
    blobs = []
    for attempt in ("a", "b"):
        out = tmp_path / f"{attempt}.mcap"
        result = record(config, 11, out=out, driver=neo4j_driver, database=neo4j_settings.database, handle_sigint=False)
        cleanup.append(result.header.run_id)
        blobs.append(out.read_bytes())
    assert len(blobs[0]) > 1000 and blobs[0] == blobs[1]


def test_live_offline_and_replay_graphs_share_one_fingerprint(tmp_path, neo4j_driver, neo4j_settings, cleanup) -> None:
    db = neo4j_settings.database
    out = tmp_path / "live.mcap"
    result = record(resolve_config("experiment-10", sim_seconds=8, tutor="scripted"), 4, out=out,
                    driver=neo4j_driver, database=db, handle_sigint=False)
    run = result.header.run_id
    offline, scratch = f"{run}-offline", scratch_run_id(run)
    cleanup.extend([run, offline, scratch])
    live = graph_fingerprint(neo4j_driver, db, run)
    events, _ = read_events(out)
    assert project_events_as(neo4j_driver, db, events, offline) == len(events)
    assert graph_fingerprint(neo4j_driver, db, offline) == live
    replayed = replay(out, driver=neo4j_driver, database=db, keep_scratch=True, graph_sink=graph_sink)  # a graph on request
    assert replayed.difference is None
    assert graph_fingerprint(neo4j_driver, db, scratch) == live, "the replay built the recorded run's graph"
    assert graph_fingerprint(neo4j_driver, db, run) == live, "the recorded run's graph was not touched"
