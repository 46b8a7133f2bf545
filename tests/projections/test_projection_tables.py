"""Table-specific projection tests: layout, many runs in one folder, decision columns, and the
window between a flush's data files and its position file."""

from __future__ import annotations

import json

import polars as pl

from tests.factories import synthetic as _synthetic
from projections.project import project_log
from projections.tables import TableProjector
from recorders.events import DecisionMade


def test_many_runs_share_a_folder(tmp_path) -> None:
    out = tmp_path / "t"
    for run, seed in (("run-a", 1), ("run-b", 2)):
        log = _synthetic.write_log(tmp_path / f"{run}.mcap", _synthetic.events(run, 600, seed=seed))
        project_log(log, {"t": TableProjector(out)})
    states = pl.scan_parquet(out / "states" / "*.parquet").collect()
    assert sorted(states["run"].unique().to_list()) == ["run-a", "run-b"]
    runs = pl.read_parquet(out / "runs" / "*.parquet").sort("run")
    assert runs["run"].to_list() == ["run-a", "run-b"]
    assert runs["ended_reason"].to_list() == ["completed", "completed"]
    p = TableProjector(out)
    assert p.drop("run-a") > 0
    assert p.counts("run-a")["state_created"] == 0 and p.counts("run-b")["state_created"] > 0


def test_decisions_hold_outcome_and_candidates(tmp_path) -> None:
    events = list(_synthetic.events("run-d", 800, seed=3))
    p = TableProjector(tmp_path)
    for i, e in enumerate(events):
        p.process_event(i, e)
    p.flush()
    table = pl.read_parquet(tmp_path / "decisions" / "run-d.parquet").sort("index")
    made = [(i, e) for i, e in enumerate(events) if isinstance(e, DecisionMade)]
    assert table["index"].to_list() == [i for i, _ in made]
    first = made[0][1]
    row = table.row(0, named=True)
    assert row["outcome"] == first.outcome and row["n_candidates"] == len(first.candidates)
    assert row["n_similar"] == len(first.similar_states) and row["best_value"] == first.best_value
    assert row["chosen"] == first.chosen and row["chosen_node_ids"] == list(first.candidates[first.chosen].node_ids)


def test_rows_past_the_stored_position_are_cut_on_resume(tmp_path) -> None:
    """Killed after renaming the data files but before the position file: resume equals a clean pass."""
    log = _synthetic.write_log(tmp_path / "r.mcap", _synthetic.events("run-k", 900, seed=5))
    clean_dir, dirty_dir = tmp_path / "clean", tmp_path / "dirty"
    project_log(log, {"t": TableProjector(clean_dir)})
    clean = TableProjector(clean_dir).fingerprint("run-k")
    p = TableProjector(dirty_dir, batch_size=100)
    project_log(log, {"t": p})
    position_file = dirty_dir / "_positions" / "run-k.json"
    position_file.write_text(json.dumps({"run": "run-k", "name": "tables", "position": 400}))
    stale = pl.read_parquet(dirty_dir / "perceptions" / "run-k.parquet")["index"]
    assert (stale > 400).any()  # rows past the position: a naive resume would append them twice
    result = project_log(log, {"t": TableProjector(dirty_dir, batch_size=100)})
    assert result.before["t"] == 400
    assert TableProjector(dirty_dir).fingerprint("run-k") == clean
    assert TableProjector(dirty_dir).counts("run-k") == TableProjector(clean_dir).counts("run-k")
    assert not list(dirty_dir.rglob("*.tmp"))
