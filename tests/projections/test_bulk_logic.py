"""The pure parts of ``mhbp project --rebuild``: reading and checking logs, the importer's files, progress lines.

(The rebuild itself, against a real Neo4j, is ``test_bulk_rebuild.py``.)
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import polars as pl
import pytest

from mhbp import cypher, paths
from mhbp.errors import LogError, ServerError
from mhbp.graphdb import importer
from projections import bulk, bulk_files, bulk_progress
from projections.rows import action_row, perception_row, reward_row, state_row
from recorders.events import FeedbackGiven, MacroActionCreated, PerceptionRecorded, StateCreated
from tests.factories import synthetic as _synthetic


def _log(tmp_path: Path, run: str = "bulk-a", n: int = 600, **graph) -> Path:  # noqa: ANN003
    return _synthetic.write_log(tmp_path / f"{run}.mcap", _synthetic.events(run, n, seed=5, **graph))


def test_columns_are_the_rows_of_the_projector() -> None:
    """Every node kind's columns are exactly the keys of the row the projector writes."""
    makers = {MacroActionCreated: action_row, PerceptionRecorded: perception_row, StateCreated: state_row,
              FeedbackGiven: reward_row}
    seen = {}
    for event in _synthetic.events("cols", 400, seed=2):
        if type(event) in makers:
            seen[type(event)] = makers[type(event)](event)
    kinds = {MacroActionCreated: "actions", PerceptionRecorded: "perceptions", StateCreated: "states", FeedbackGiven: "rewards"}
    assert set(seen) == set(kinds)
    for cls, row in seen.items():
        assert list(row) == list(bulk.COLUMNS[kinds[cls]]), cls


def test_every_list_property_gets_its_empty_list_back() -> None:
    """``bulk_empty_lists`` restores [] for exactly the list columns (the importer drops empty lists)."""
    text = cypher.load("bulk_empty_lists")
    restored = set(re.findall(r"n\.(\w+) = coalesce", text))
    lists = {name for columns in bulk.COLUMNS.values() for name, kind in columns.items() if kind.endswith("[]")}
    assert restored == lists == {"parents", "perception_ids", "names", "values", "action_ids"}


def test_a_log_reads_into_its_nodes_and_position(tmp_path: Path) -> None:
    log = _log(tmp_path, generic_sequence=True)
    run = bulk.read_run(log)
    events = list(_synthetic.events("bulk-a", 600, seed=5, generic_sequence=True))
    assert run.run_id == "bulk-a" and run.last_index == len(events) - 1 and run.events == 600
    counts = {kind: sum(isinstance(e, cls) for e in events) for kind, cls in
              (("actions", MacroActionCreated), ("perceptions", PerceptionRecorded), ("states", StateCreated),
               ("rewards", FeedbackGiven))}
    assert {k: f.height for k, f in run.frames.items()} == counts
    chain = sorted((e.t_ns, e.state_id if isinstance(e, StateCreated) else e.reward_id)
                   for e in events if isinstance(e, (StateCreated, FeedbackGiven)))
    generic = sorted([*chain, *((e.t_ns, e.action_id) for e in events if isinstance(e, MacroActionCreated))])
    assert run.position() == {"position": 599, "chain_tail": list(chain[-1]), "generic_tail": list(generic[-1])}
    assert bulk.read_run(_log(tmp_path, "bulk-b")).position()["generic_tail"] is None


def test_lists_are_written_as_text_the_importer_reads_back_exactly(tmp_path: Path) -> None:
    run = bulk.read_run(_log(tmp_path))
    states = run.frames["states"]
    source = [e for e in _synthetic.events("bulk-a", 600, seed=5) if isinstance(e, StateCreated)]
    for text, event in zip(states["values"].to_list(), source, strict=True):
        items = [] if text == "" else [float(v) for v in text.split(bulk.ARRAY_DELIMITER)]
        assert items == [event.values[n] for n in sorted(event.values)]  # exact: shortest round-trip floats


def test_an_empty_string_in_a_list_is_refused(tmp_path: Path) -> None:
    with pytest.raises(LogError, match="property 'names' holds the item ''"):
        bulk._array_texts([["a"], [""]], "string", "x.mcap: states property 'names'")


def test_a_truncated_log_is_refused_naming_it(tmp_path: Path) -> None:
    whole = _log(tmp_path, n=5000)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole.read_bytes()[: whole.stat().st_size // 2])
    with pytest.raises(LogError, match=rf"{re.escape(str(cut))}: truncated after event \d+.*complete logs only"):
        bulk.read_runs([whole, cut])


def test_two_logs_of_one_run_are_refused_naming_both(tmp_path: Path) -> None:
    first = _log(tmp_path)
    second = tmp_path / "again.mcap"
    second.write_bytes(first.read_bytes())
    with pytest.raises(LogError, match=rf"{re.escape(str(second))}: run 'bulk-a' is also the run of {re.escape(str(first))}"):
        bulk.read_runs([first, second])


def test_log_paths_expand_folders_and_name_each_file_once(tmp_path: Path) -> None:
    a, b = _log(tmp_path, "a", 50), _log(tmp_path, "b", 50)
    (tmp_path / "c.mcap.partial").write_bytes(b"")
    assert bulk.log_paths([tmp_path, a]) == [a, b]
    with pytest.raises(LogError, match="no such log file or folder"):
        bulk.log_paths([tmp_path / "nothing"])
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(LogError, match=r"no \*\.mcap logs in this folder"):
        bulk.log_paths([empty])
    assert len(bulk.log_paths(sorted(paths.LOGS_DIR.glob("*.mcap")))) >= 12


def _pairs(path: Path) -> list[tuple[int, int]]:
    return [tuple(r) for r in pl.read_csv(path, has_header=False).rows()]


def test_files_hold_the_projector_relationships(tmp_path: Path) -> None:
    runs = bulk.read_runs([_log(tmp_path, "r0", created_rel=True, generic_sequence=True),
                           _log(tmp_path, "r1", sequence_rel="SpecificSEQUENCE")])
    files = bulk_files.write_files(runs, tmp_path / "files")
    r0 = runs[0].frames
    chain = pl.concat([r0["states"].select("t_ns", "id"), r0["rewards"].select("t_ns", "id")]).sort("t_ns", "id")["id"].to_list()
    assert _pairs(files.relationships["SEQUENCE"][1]) == list(zip(chain, chain[1:]))
    assert [p.name for p in files.relationships["SpecificSEQUENCE"][1:]] == ["run-1.SpecificSEQUENCE.csv"]
    offset = bulk_files.RUN_STRIDE
    assert all(a > offset and b > offset for a, b in _pairs(files.relationships["SpecificSEQUENCE"][1]))
    linked = r0["perceptions"].filter(pl.col("action_id").is_in(r0["actions"]["id"].implode()))
    assert files.relationship_count["CREATED"] == linked.height > 0
    assert files.node_count == {bulk.LABELS[k]: runs[0].frames[k].height + runs[1].frames[k].height for k in bulk.LABELS}
    header = (tmp_path / "files" / "State.header.csv").read_text()
    assert header == ":ID,run,id:long,t_ns:long,perception_ids:long[],names:string[],values:double[],action_ids:long[]\n"
    assert all(p.name.endswith("Action.csv") for p in files.multiline)  # the fig. 16 source spans lines


def test_importer_paths_must_be_plain(tmp_path: Path) -> None:
    assert importer._list([Path("/a/b-c_d.csv"), Path("/e.csv")]) == "/a/b-c_d.csv,/e.csv"
    with pytest.raises(ServerError, match="cannot be given the file"):
        importer._list([Path("/a,b/c.csv")])


def test_piped_progress_is_lines(monkeypatch: pytest.MonkeyPatch) -> None:
    out = io.StringIO()
    lines = bulk_progress.Lines(out)
    monkeypatch.setattr(bulk_progress, "LINE_EVERY_S", 0.0)
    lines.stage("reading logs", 200)
    lines.update(50)
    lines.note("Neo4j (pid 1) stopped.")
    lines.stage("importing", 1)
    lines.update(0.5)
    lines.close()
    shown = out.getvalue().splitlines()
    assert shown[0] == "rebuild: reading logs 50/200 (25%)"
    assert shown[1] == "rebuild: Neo4j (pid 1) stopped."
    assert re.fullmatch(r"rebuild: reading logs done in \d+\.\d s", shown[2])
    assert shown[3] == "rebuild: importing (50%)"
    assert re.fullmatch(r"rebuild: importing done in \d+\.\d s", shown[4]) and len(shown) == 5


def test_the_importer_reads_files_of_multi_line_fields_with_a_buffer_larger_than_the_largest(tmp_path: Path) -> None:
    """A 30-minute run's Action file (4.3 MB of multi-line source texts) split inside a field with
    the importer's 4 MiB default buffer; the buffer is the largest such file and one MiB more."""
    from mhbp.graphdb.importer import READ_BUFFER_MIB, read_buffer_mib

    small, large = tmp_path / "run-0.Action.csv", tmp_path / "run-1.Action.csv"
    small.write_bytes(b"x" * 1000)
    large.write_bytes(b"x" * (4 * 2**20 + 300_000))
    assert read_buffer_mib([]) == READ_BUFFER_MIB == read_buffer_mib([small])
    assert read_buffer_mib([small, large]) == 6
