"""The graph is a sink a run asks for (``mhbp.run.graph_sink``): the paths that write no graph and read
none run with no Neo4j server at all. Every command here runs as a child whose ``NEO4J_URI`` points at
a closed port (``tests/harness.py``), so a path that still opened a driver would fail with "no Neo4j
answers"; the one that writes a graph (``--graph live``) fails in one line naming the server."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mhbp.paths import LOGS_DIR
from recorders.reader import read_events
from tests.harness import DEAD_NEO4J_URI, run

pytestmark = pytest.mark.mujoco  # the children record, replay and render a simulated body


def test_record_with_no_graph_and_the_default_memory_needs_no_server(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    done = run("record", "experiment-09", "--sim-seconds", "4", "--graph", "none", "-q", "-o", out)
    assert done.code == 0, done.err
    assert "no graph: project it with 'mhbp project LOG'" in done.out
    events, status = read_events(out)
    assert status.complete and events[-1].reason == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


def test_replay_render_and_export_need_no_server(tmp_path: Path) -> None:
    log = LOGS_DIR / "experiment-09.mcap"
    replayed = run("replay", log, "-q")
    assert replayed.code == 0, replayed.err
    assert f"all {len(read_events(log)[0])} events equal the log's" in replayed.out
    video = tmp_path / "v.mp4"
    rendered = run("render", log, "--to", "1", "--size", "64x48", "-q", "-o", video)
    assert rendered.code == 0, rendered.err
    assert "wrote" in rendered.out and b"ftyp" in video.read_bytes()[:16]
    view = tmp_path / "v.foxglove.mcap"
    exported = run("export", "foxglove", log, "--to", "1", "-q", "-o", view)
    assert exported.code == 0, exported.err
    assert "30 poses" in exported.out and view.read_bytes()[:8] == b"\x89MCAP0\r\n"


def test_the_live_graph_without_a_server_is_one_line_naming_it(tmp_path: Path) -> None:
    done = run("record", "experiment-09", "--sim-seconds", "4", "--graph", "live", "-q", "-o", tmp_path / "run.mcap")
    line = done.one_error_line()
    assert f"no Neo4j answers at {DEAD_NEO4J_URI}" in line, line
    assert list(tmp_path.iterdir()) == [], "no log and no partial"


def test_the_learning_benchmark_needs_no_server(tmp_path: Path) -> None:
    """The smoke tier with one agent and one seed (3 simulated minutes): the sweep machinery, in this
    process, with no graph; the full smoke tier is in tests/benchmark."""
    out = tmp_path / "bench"
    done = run("benchmark", "learning", "--tier", "smoke", "--agents", "oracle", "--seeds", "4", "-q", "-o", out, timeout=600)
    assert done.code == 0, done.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["agents_run"] == ["oracle"] and len(list(out.glob("*.mcap"))) == 1
