"""``mhbp project`` and ``mhbp graph`` end to end on real logs and the real Neo4j."""

from __future__ import annotations

import pytest

from tests.harness import invoke
from tests.factories import synthetic as _synthetic
from projections.fingerprint import graph_drop, graph_fingerprint



@pytest.fixture()
def cleanup(neo4j_driver, neo4j_settings, run_id):  # noqa: ANN001, ANN201
    yield
    graph_drop(neo4j_driver, neo4j_settings.database, run_id)


def _mhbp(*args: str):  # noqa: ANN202
    return invoke(*args)


def test_project_prints_what_it_wrote_then_nothing_to_do(tmp_path, run_id, neo4j_driver, neo4j_settings, cleanup) -> None:
    log = _synthetic.write_log(tmp_path / "r.mcap", _synthetic.events(run_id, 800, seed=3, created_rel=True))
    first = _mhbp("project", str(log), "--tables", str(tmp_path / "t"), "--no-progress")
    assert first.code == 0, first.output
    assert "applied events 0..799 (800 events)" in first.output and "(+" in first.output
    assert ":Perception" in first.output and "[:CREATED]" in first.output and "perceptions" in first.output
    assert (tmp_path / "t" / "perceptions" / f"{run_id}.parquet").is_file()
    fp = graph_fingerprint(neo4j_driver, neo4j_settings.database, run_id)
    second = _mhbp("project", str(log), "--tables", str(tmp_path / "t"), "--no-progress")
    assert second.code == 0 and "already projected up to event 799: nothing to do" in second.output
    shown = _mhbp("graph", "fingerprint", run_id)
    assert shown.code == 0 and shown.output.strip() == fp
    stats = _mhbp("graph", "stats", run_id)
    assert stats.code == 0 and ":Action" in stats.output and "[:SEQUENCE]" in stats.output
    dropped = _mhbp("graph", "drop", run_id)
    assert dropped.code == 0 and "deleted" in dropped.output
    gone = _mhbp("graph", "stats", run_id)
    assert gone.code != 0 and "not in the graph" in gone.output


def test_project_a_truncated_log_says_so(tmp_path, run_id, cleanup) -> None:
    whole = _synthetic.write_log(tmp_path / "w.mcap", _synthetic.events(run_id, 5000, seed=3))
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole.read_bytes()[: whole.stat().st_size // 2])
    result = _mhbp("project", str(cut), "--no-progress")
    assert result.code == 0, result.output
    assert "truncated after event" in result.output and "projecting up to its last whole event" in result.output


def test_project_refuses_a_newer_schema_and_writes_nothing(tmp_path, run_id, neo4j_driver, neo4j_settings) -> None:
    stream = _synthetic.events(run_id, 200, seed=3)
    next(stream)
    log = _synthetic.write_log(tmp_path / "f.mcap", iter([_synthetic.header(run_id, schema_version=42), *stream]))
    result = _mhbp("project", str(log), "--tables", str(tmp_path / "t"), "--no-progress")
    assert result.code != 0
    assert "schema version 42" in result.output
    assert not (tmp_path / "t").exists()
    assert graph_drop(neo4j_driver, neo4j_settings.database, run_id) == 0


def test_project_needs_a_target(tmp_path, run_id) -> None:
    log = _synthetic.write_log(tmp_path / "r.mcap", _synthetic.events(run_id, 50, seed=3))
    result = _mhbp("project", str(log), "--no-neo4j", "--no-progress")
    assert result.code != 0 and "--tables DIR" in result.output


def test_project_rebuilds_a_graph_that_is_ahead_of_its_log(tmp_path, run_id, neo4j_driver, neo4j_settings, cleanup) -> None:
    """A graph past the log's last event (a killed recorder's, before issue 16 item 3) is rebuilt, with a notice."""
    events = list(_synthetic.events(run_id, 900, seed=4))
    longer = _synthetic.write_log(tmp_path / "long.mcap", iter(events))
    shorter = _synthetic.write_log(tmp_path / "short.mcap", iter(events[:600]))
    fresh = _mhbp("project", str(shorter), "--no-progress")
    assert fresh.code == 0, fresh.output
    expected = graph_fingerprint(neo4j_driver, neo4j_settings.database, run_id)
    assert _mhbp("project", str(longer), "--no-progress").code == 0  # now the graph is ahead of `shorter`
    again = _mhbp("project", str(shorter), "--no-progress")
    assert again.code == 0, again.output
    assert "nothing to do" not in again.output
    assert "past the log's last event 599" in again.output and "rebuilt from the log" in again.output
    assert graph_fingerprint(neo4j_driver, neo4j_settings.database, run_id) == expected


def test_project_rebuilds_a_graph_holding_events_its_log_lacks(tmp_path, run_id, neo4j_driver, neo4j_settings, cleanup) -> None:
    """Same run id, same length, other events: the counts up to the stored position give it away."""
    mine = _synthetic.write_log(tmp_path / "mine.mcap", _synthetic.events(run_id, 700, seed=5))
    other = _synthetic.write_log(tmp_path / "other.mcap", _synthetic.events(run_id, 700, seed=6))
    assert _mhbp("project", str(mine), "--no-progress").code == 0
    expected = graph_fingerprint(neo4j_driver, neo4j_settings.database, run_id)
    assert _mhbp("project", str(other), "--no-progress").code == 0
    back = _mhbp("project", str(mine), "--no-progress")
    assert back.code == 0, back.output
    assert "was not a projection of this log" in back.output
    assert graph_fingerprint(neo4j_driver, neo4j_settings.database, run_id) == expected
