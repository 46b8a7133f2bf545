"""Golden files: each shipped log is paired with the dump it must project to (``data/golden``),
like mcap's conformance data — the log's bytes, its event count, and its graph's canonical
fingerprint and counts. A change to the projector (or to a shipped log) shows up here."""

from __future__ import annotations

import hashlib
import json

import pytest

from mhbp.paths import DATA_DIR, LOGS_DIR
from projections.project import project_events_as
from mhbp.replay.shipped import SHIPPED, golden_path
from projections.fingerprint import graph_drop, graph_fingerprint, graph_stats
from recorders.reader import read_events


def test_every_shipped_log_has_a_golden_dump() -> None:
    assert sorted(p.stem for p in LOGS_DIR.glob("*.mcap")) == sorted(SHIPPED)
    assert sorted(p.stem for p in (DATA_DIR / "golden").glob("*.json")) == sorted(SHIPPED)


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_log_projects_to_its_golden_graph(name, neo4j_driver, neo4j_settings, run_id) -> None:
    golden = json.loads(golden_path(name).read_text(encoding="utf-8"))
    log = LOGS_DIR / f"{name}.mcap"
    assert hashlib.sha256(log.read_bytes()).hexdigest() == golden["log_sha256"], "the log is not the one the dump was made from"
    events, status = read_events(log)
    assert status.complete and len(events) == golden["events"]
    db = neo4j_settings.database
    try:
        project_events_as(neo4j_driver, db, events, run_id)
        labels, types = graph_stats(neo4j_driver, db, run_id)
        assert dict(sorted(labels.items())) == golden["nodes"]
        assert dict(sorted(types.items())) == golden["relationships"]
        assert graph_fingerprint(neo4j_driver, db, run_id) == golden["graph_fingerprint"]
    finally:
        graph_drop(neo4j_driver, db, run_id)
