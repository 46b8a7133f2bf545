"""``mhbp log info | cat | recover`` on real logs: output, filters, and one-line errors.

The commands are run from a root app holding only the ``log`` group (registered exactly as
``mhbp.cli`` does), so these tests do not depend on the other areas' commands importing.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import typer

from mhbp.cli import log as cli_log
from tests.factories.samples import one_of_each, sample_header, sample_run
from recorders.events import encode
from recorders.writer import LogWriter
from tests.harness import invoke


def log_cli() -> typer.Typer:
    """A root app with just ``mhbp log`` registered on it."""
    root = typer.Typer(name="mhbp", pretty_exceptions_enable=False)

    @root.callback()
    def _root() -> None:
        """mHBP command line."""

    cli_log.register(root)
    return root


def run(*args: str):
    return invoke("log", *args, app=log_cli())


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    path = tmp_path_factory.mktemp("cli") / "run.mcap"
    header = sample_header(run_id="run-cli", seed=3)
    events = [header, *sample_run(4, np.random.default_rng(3)), *one_of_each(5_000_000_000)]
    with LogWriter(path, header, chunk_size=4096) as writer:  # small chunks: a cut keeps several
        for event in events[1:-1]:
            writer.write(event)
        writer.close(events[-1])
    return path, events


def test_info_summarises_header_counts_and_duration(log: tuple[Path, list]) -> None:
    path, events = log
    result = run("info", path)
    assert result.code == 0, result.output
    out = result.output
    assert "complete:" in out and f"{len(events)} events" in out and "ended: completed" in out
    assert "run-cli (experiment baseline, seed 3)" in out
    assert f"{(events[-1].t_ns - events[0].t_ns) / 1e9:.3f} s" in out
    kinds = {}
    for e in events:
        kinds[e.KIND] = kinds.get(e.KIND, 0) + 1
    for kind, count in kinds.items():
        assert any(line.split() == [kind, str(count)] for line in out.splitlines()), kind


def test_cat_prints_one_line_per_event_and_filters_by_kind(log: tuple[Path, list]) -> None:
    path, events = log
    result = run("cat", path)
    assert result.code == 0, result.output
    lines = result.output.splitlines()
    assert len(lines) == len(events)
    assert lines[0].split()[:3] == ["0", "0.000000s", "run_started"]
    filtered = run("cat", path, "--kind", "feedback_given", "-k", "run_ended")
    wanted = [i for i, e in enumerate(events) if e.KIND in ("feedback_given", "run_ended")]
    assert [int(line.split()[0]) for line in filtered.output.splitlines()] == wanted


def test_cat_json_lines_hold_the_canonical_json(log: tuple[Path, list]) -> None:
    path, events = log
    result = run("cat", path, "--json")
    assert result.code == 0, result.output
    lines = result.output.splitlines()
    assert len(lines) == len(events)
    for index, (line, event) in enumerate(zip(lines, events, strict=True)):
        row = json.loads(line)
        assert (row["index"], row["kind"]) == (index, event.KIND)
        assert encode(event).decode() in line  # byte-for-byte the canonical form
        assert row["event"] == json.loads(encode(event))


def test_bad_input_gives_one_line_and_a_nonzero_exit(log: tuple[Path, list], tmp_path: Path) -> None:
    path, _ = log
    unknown = run("cat", path, "--kind", "decision")
    assert unknown.code != 0
    assert unknown.output.strip().count("\n") == 0 and "did you mean 'decision_made'" in unknown.output
    missing = run("info", tmp_path / "nope.mcap")
    assert missing.code != 0 and "no such log file" in missing.output
    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"not an mcap file at all")
    bad = run("info", garbage)
    assert bad.code != 0 and "byte 0: bad magic" in bad.output
    assert bad.output.startswith("error: ") and "Traceback" not in bad.output


def test_cat_on_a_truncated_log_prints_what_is_readable_and_says_so(log: tuple[Path, list], tmp_path: Path) -> None:
    path, events = log
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    result = invoke("log", "cat", str(cut), app=log_cli())
    assert result.code == 0
    note = [line for line in result.output.splitlines() if line.startswith("note: ")]
    assert len(note) == 1 and "truncated after event" in note[0]
    printed = [line for line in result.output.splitlines() if not line.startswith("note: ")]
    assert 0 < len(printed) < len(events)
    assert [int(line.split()[0]) for line in printed] == list(range(len(printed)))
