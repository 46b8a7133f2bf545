"""``mhbp report`` on small logs built from events: numbers match the events, plots are real PNGs."""

from __future__ import annotations

import csv
import struct
from collections import Counter
from pathlib import Path

import pytest

from mhbp.errors import MhbpError
from mhbp.config.experiments import load_config
from mhbp.report.write import write_report
from recorders.events import DecisionMade, FeedbackGiven, MicroActionExecuted
from tests.factories.report_runs import run_events, write_log
from tests.harness import invoke

RUNS = (("experiment-04", 3, 30), ("experiment-09", 5, 40))
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, list]]:
    folder = tmp_path_factory.mktemp("logs")
    out = {}
    for experiment, seed, cycles in RUNS:
        events = run_events(experiment, seed, cycles)
        out[experiment] = (write_log(folder / f"{experiment}.mcap", events), events)
    return out


@pytest.fixture(scope="module")
def report(logs, tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("report") / "out"
    return write_report([path for path, _ in logs.values()], out)


def expected(events: list) -> dict[str, object]:
    decisions = [e for e in events if isinstance(e, DecisionMade)]
    feedback = [e for e in events if isinstance(e, FeedbackGiven)]
    rewards = [e.value for e in feedback if e.source != "pain"]
    similar = [len(d.similar_states) for d in decisions]
    best = [d.best_value for d in decisions if d.best_value is not None]
    outcomes = Counter(d.outcome for d in decisions)
    return {
        "cycles": len(decisions),
        **{o: outcomes.get(o, 0) for o in ("decide", "brainstorm", "babble", "perceive", "nothing")},
        "similar_mean": sum(similar) / len(similar),
        "similar_max": max(similar),
        "best_value_max": max(best),
        "best_value_mean": sum(best) / len(best),
        "rewards_count": len(rewards),
        "rewards_sum": sum(rewards),
        "pain_recorded": sum(1 for e in feedback if e.source == "pain"),
        "pain_felt": sum(1 for e in events if isinstance(e, MicroActionExecuted) and e.pain),
    }


def test_csv_numbers_match_the_events(report, logs) -> None:
    rows = {row["experiment"]: row for row in csv.DictReader(report.csv.open())}
    assert set(rows) == set(logs)
    for experiment, (_, events) in logs.items():
        row, want = rows[experiment], expected(events)
        for key, value in want.items():
            if isinstance(value, float):
                assert float(row[key]) == pytest.approx(value, abs=1e-3), (experiment, key)
            else:
                assert int(row[key]) == value, (experiment, key)
    # the two configs differ where the thesis says: pain is recorded in 9, not in 4
    assert int(rows["experiment-04"]["pain_recorded"]) == 0 < int(rows["experiment-04"]["pain_felt"])
    assert int(rows["experiment-09"]["pain_recorded"]) == int(rows["experiment-09"]["pain_felt"]) > 0


def test_markdown_has_the_table_and_thesis_next_to_run(report, logs) -> None:
    text = report.markdown.read_text()
    for experiment, (_, events) in logs.items():
        want = expected(events)
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| {experiment} |"))
        assert f"| {want['cycles']} |" in line
        assert load_config(experiment).thesis_result in text
        section = text.split(f"### {experiment}")[1].split("###")[0]
        assert "**Thesis:**" in section and "**This run:**" in section
        assert f"In {want['cycles']} cycles" in section
        assert f"decided {want['decide']} times" in section
        assert f"received {want['rewards_count']} rewards" in section
    for name in ("rewards_pain.png", "outcomes.png", "similar_states.png", "path_values.png"):
        assert f"]({name})" in text


def _png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC, f"{path.name} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_every_plot_is_a_real_png(report) -> None:
    from PIL import Image

    assert len(report.plots) == 4
    for path in report.plots:
        assert path.is_file()
        assert path.stat().st_size > 10_000, f"{path.name} is suspiciously small"
        width, height = _png_size(path)
        assert width >= 500 and height >= 400
        with Image.open(path) as image:
            image.verify()
        with Image.open(path) as image:
            colours = image.convert("RGB").getcolors(maxcolors=1_000_000)
        assert colours is not None and len(colours) > 20, f"{path.name} looks blank"


def test_no_input_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(MhbpError, match="no logs to report on"):
        write_report([], tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_bad_input_leaves_no_partial_report(logs, tmp_path: Path) -> None:
    bad = tmp_path / "garbage.mcap"
    bad.write_bytes(b"this is not an mcap file at all" * 10)
    good = next(iter(logs.values()))[0]
    with pytest.raises(MhbpError) as info:
        write_report([good, bad], tmp_path / "out")
    assert "garbage.mcap" in str(info.value)
    assert not (tmp_path / "out").exists()
    missing = tmp_path / "missing.mcap"
    with pytest.raises(MhbpError, match="missing.mcap"):
        write_report([missing], tmp_path / "out")


def test_cli_writes_the_report(logs, tmp_path: Path) -> None:
    path = logs["experiment-09"][0]
    result = invoke("report", str(path), "-o", str(tmp_path / "r"))
    assert result.code == 0, result.output
    assert "report on 1 run(s)" in result.output
    rows = list(csv.DictReader((tmp_path / "r" / "report.csv").open()))
    assert [r["experiment"] for r in rows] == ["experiment-09"]
    assert (tmp_path / "r" / "outcomes.png").read_bytes()[:8] == PNG_MAGIC


def test_a_tables_folder_gives_the_same_figures(logs, report, tmp_path: Path) -> None:
    """Reading the projector's Parquet folder (two runs in one folder) equals projecting the logs."""
    from projections.project import project_log
    from projections.tables import TableProjector

    tables = tmp_path / "tables"
    for path, _ in logs.values():
        project_log(path, {"tables": TableProjector(tables)})
    again = write_report([tables], tmp_path / "out")
    assert [f.row() for f in again.figures] == [f.row() for f in report.figures]


def test_a_folder_without_tables_is_refused(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    with pytest.raises(MhbpError, match="not a folder of Parquet tables"):
        write_report([tmp_path / "empty"], tmp_path / "out")


def test_cli_default_out_matches_report_module() -> None:
    """The CLI keeps its own copy of the default folder (to import matplotlib only on use)."""
    from mhbp.cli import report as cli_report
    from mhbp.report import write as report

    assert cli_report.DEFAULT_OUT == report.DEFAULT_OUT
