"""Logs of event schema version 1 (Python's ``json`` bytes, before the msgspec codec) still read,
project to the graph they always did, and replay. The shipped logs as they were before the codec
change are kept here as fixtures (``data/v1``, with their golden dumps)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from projections.fingerprint import graph_drop, graph_fingerprint
from projections.project import project_events_as
from recorders.events import SCHEMA_VERSION, decode, encode
from recorders.reader import open_log, read_events
from recorders.versions import version_mismatches

V1 = Path(__file__).parent / "data" / "v1"
LOGS = sorted(p.stem for p in V1.glob("*.mcap"))


def test_the_fixtures_are_version_1_logs() -> None:
    assert len(LOGS) == 12
    for name in LOGS:
        reader = open_log(V1 / f"{name}.mcap")
        assert reader.header.schema_version == 1 < SCHEMA_VERSION
        _, _, _, data = next(reader.raw())
        assert not data.startswith(b'{"v":'), "a v1 payload has its keys in plain sorted order"


@pytest.mark.parametrize("name", LOGS)
def test_a_v1_log_reads_and_projects_to_its_golden_graph(name, neo4j_driver, neo4j_settings, run_id) -> None:
    log = V1 / f"{name}.mcap"
    golden = json.loads((V1 / "golden" / f"{name}.json").read_text(encoding="utf-8"))
    assert hashlib.sha256(log.read_bytes()).hexdigest() == golden["log_sha256"]
    events, status = read_events(log)
    assert status.complete and len(events) == golden["events"]
    for event in events:  # today's bytes of the same event read back as the same event
        assert decode(event.KIND, encode(event)) == event
    db = neo4j_settings.database
    try:
        project_events_as(neo4j_driver, db, events, run_id)
        assert graph_fingerprint(neo4j_driver, db, run_id) == golden["graph_fingerprint"]
    finally:
        graph_drop(neo4j_driver, db, run_id)


@pytest.mark.parametrize("name", ["baseline", "experiment-11"])
def test_a_v1_log_replays_exactly(name, neo4j_driver, neo4j_settings) -> None:
    from mhbp.replay.run import replay

    log = V1 / f"{name}.mcap"
    assert version_mismatches(dict(open_log(log).header.versions)) == []  # msgspec: not recorded, not needed
    result = replay(log, driver=neo4j_driver, database=neo4j_settings.database)
    assert result.difference is None and result.compared == result.logged


def test_a_package_added_later_is_no_mismatch_but_a_changed_one_is() -> None:
    from recorders.versions import current_versions

    now = current_versions()
    old = {k: v for k, v in now.items() if k != "msgspec"}
    assert version_mismatches(old) == []
    assert version_mismatches({**now, "msgspec": "0.0.1"}) == [
        f"msgspec: the log was recorded with 0.0.1, this environment has {now['msgspec']}"
    ]
