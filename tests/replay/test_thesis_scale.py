"""The thesis-scale experiment 11 (3 simulated hours, not shipped): its committed summary
(data/golden/thesis-scale/experiment-11.json) is consistent, and re-recording its first 10
simulated minutes gives exactly the summary's first 10 minutes (events, fingerprint, curves)."""

from __future__ import annotations

import json

import pytest

from mhbp.paths import DATA_DIR

GOLDEN = DATA_DIR / "golden" / "thesis-scale" / "experiment-11.json"


def _golden() -> dict:
    return json.loads(GOLDEN.read_text(encoding="utf-8"))


def test_the_summary_is_consistent() -> None:
    golden = _golden()
    minutes, prefix = golden["minutes"], golden["prefix"]
    assert golden["experiment"] == "experiment-11" and golden["seed"] == 1
    assert prefix["minutes"] == 10 and prefix["curves"] == minutes[:10]
    assert [m["minute"] for m in minutes] == list(range(len(minutes)))
    assert sum(m["cycles"] for m in minutes) == golden["events"]["decision_made"]
    assert sum(m["cycles"] for m in prefix["curves"]) == prefix["events"]["decision_made"]
    assert all(0 <= m["hand_over_head_s"] <= 60 and m["decisions"] <= m["cycles"] for m in minutes)


@pytest.mark.slow
@pytest.mark.mujoco
@pytest.mark.timeout(1800)
def test_the_first_10_minutes_record_again_to_the_summary(tmp_path, neo4j_driver, neo4j_settings) -> None:
    from mhbp.report.minute_curves import prefix
    from mhbp.run.record import record, resolve_config
    from projections.fingerprint import graph_drop
    from recorders.reader import open_log

    golden = _golden()
    config = resolve_config("experiment-11", sim_seconds=600.0, tutor="scripted")
    out = tmp_path / "exp11-10min.mcap"
    result = record(config, golden["seed"], out=out, driver=neo4j_driver, database=neo4j_settings.database,
                    handle_sigint=False)
    try:
        again = prefix(open_log(out).events(), 10)
    finally:
        graph_drop(neo4j_driver, neo4j_settings.database, result.header.run_id)
    assert again["curves"] == golden["prefix"]["curves"]
    assert again["events"] == golden["prefix"]["events"]
    assert again["fingerprint"] == golden["prefix"]["fingerprint"]
