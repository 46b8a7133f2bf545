"""``mhbp report DIR``: a sweep folder aggregated across seeds, per experiment and ``--set`` values.

The finished tasks of ``DIR/sweep.json`` are the runs. Their Parquet tables are read from
``DIR/tables`` (written by ``mhbp sweep --project``); a log whose tables are missing or behind is
projected into it first (resumable, tables only). Then per group (experiment + one combination of
``--set`` values): every measure's mean and 95% bootstrap CI, into ``sweep.md``,
``aggregate.csv``, ``runs.csv`` and two PNG plots with bands. Everything is computed before the
first file is written.
"""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from mhbp.errors import MhbpError
from mhbp.outputs import disk_full, is_disk_full
from mhbp.report import aggregate as agg

OUTPUTS = ("sweep.md", "aggregate.csv", "runs.csv", "sweep_measures.png", "sweep_curves.png")
BOOTSTRAP_SEED = 0
GRID_POINTS = 61


@dataclass
class Group:
    """Runs of one experiment with one combination of ``--set`` values."""

    experiment: str
    sets: tuple[tuple[str, Any], ...]
    run_ids: list[str] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)
    estimates: dict[str, agg.Estimate] = field(default_factory=dict)
    curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=dict)

    @property
    def label(self) -> str:
        values = ", ".join(f"{k}={_text(v)}" for k, v in self.sets)
        return f"{self.experiment} ({values})" if values else self.experiment


@dataclass(frozen=True)
class SweepReport:
    out_dir: Path
    files: list[Path]
    groups: list[Group]
    measures: pl.DataFrame
    """Per-run measures with ``experiment``, ``seed`` and ``group`` columns."""
    failed: int
    grid_s: np.ndarray
    left_out: tuple[str, ...] = ()
    """Logs listed as done that are incomplete or unreadable: ``"<log>: <why>"``, left out of every mean."""


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


def is_sweep(path: Path) -> bool:
    """A folder written by ``mhbp sweep`` (it has ``sweep.json``)."""
    # deferred: mhbp.sweep pulls in the recorder and MuJoCo, and bands matplotlib: only for a sweep report
    from mhbp.sweep.manifest import MANIFEST

    return Path(path).is_dir() and (Path(path) / MANIFEST).is_file()


def _tables_current(tables: Path, run_id: str) -> bool:
    """True when the table projection of ``run_id`` reached its ``RunEnded`` (no log read needed)."""
    position, runs = tables / "_positions" / f"{run_id}.json", tables / "runs" / f"{run_id}.parquet"
    if not (position.exists() and runs.exists()):
        return False
    try:
        stored = int(json.loads(position.read_text())["position"])
        ended = pl.scan_parquet(runs).select("ended_index").collect()["ended_index"][0]
    except (OSError, ValueError, KeyError, TypeError, pl.exceptions.PolarsError):
        return False
    return ended is not None and int(ended) == stored


def _log_problem(path: Path) -> str | None:
    """Why the log at ``path`` cannot stand for a finished run (truncated, unreadable, not
    completed), or None when it can."""
    # deferred: the log reader, only for a sweep report
    from recorders.reader import open_log

    try:
        status = open_log(path).status()
    except MhbpError as exc:
        return exc.message.removeprefix(f"{path}: ")
    if not status.complete:
        return status.message
    if status.ended != "completed":
        return f"the run ended {status.ended!r}, not completed"
    return None


def _load(folder: Path) -> tuple[list[dict[str, Any]], int, list[str]]:
    """The finished tasks of one sweep folder (tables brought up to date), how many failed, and the
    logs listed as done that are left out (incomplete or unreadable), each with why."""
    # deferred: mhbp.sweep pulls in the recorder and MuJoCo, and bands matplotlib: only for a sweep report
    from mhbp.sweep import manifest as mf
    from mhbp.sweep.project import TABLES, project_tables

    doc = mf.load(folder)
    done = [t for t in doc["tasks"] if t["status"] == "done"]
    failed = sum(t["status"] == "failed" for t in doc["tasks"])
    for task in done:
        if not mf.log_path(folder, task["run_id"]).exists():
            raise MhbpError(f"{folder}: sweep.json lists {task['log']} as done but the file is missing",
                            hint=f"record it again with 'mhbp sweep … --resume -o {folder}'")
    left_out = []
    for task in list(done):
        problem = _log_problem(mf.log_path(folder, task["run_id"]))
        if problem is not None:
            left_out.append(f"{folder / task['log']}: {problem}")
            done.remove(task)
    if any(not _tables_current(folder / TABLES, t["run_id"]) for t in done):
        project_tables(folder)
    for task in done:
        task["experiment"] = doc["experiment"]
        task["tables"] = folder / TABLES
    return done, failed, left_out


def build(folders: Sequence[Path], *, resamples: int = agg.RESAMPLES
          ) -> tuple[list[Group], pl.DataFrame, int, np.ndarray, list[str]]:
    """Groups with their estimates and curves, the per-run measures, failures, the time grid and
    the logs left out (incomplete or unreadable, each with why)."""
    tasks: list[dict[str, Any]] = []
    failed = 0
    left_out: list[str] = []
    for folder in folders:
        done, n_failed, skipped = _load(Path(folder))
        tasks += done
        failed += n_failed
        left_out += skipped
    if not tasks:
        why = f" ({'; '.join(left_out)})" if left_out else ""
        raise MhbpError(f"no finished task in {', '.join(str(f) for f in folders)}{why}", hint="run the sweep (again) with --resume")
    groups: dict[tuple[str, str], Group] = {}
    frames, events = [], {name: [] for name in agg.CURVES}
    ends: dict[str, int] = {}
    for tables in sorted({t["tables"] for t in tasks}, key=str):
        mine = [t for t in tasks if t["tables"] == tables]
        ids = [t["run_id"] for t in mine]
        frames.append(agg.run_measures(tables, ids))
        for name, frame in agg.curve_events(tables, ids).items():
            events[name].append(frame)
        ended = pl.scan_parquet(agg.table_files(tables, "runs", ids)).select("run", "ended_t_ns").collect()
        ends.update(dict(zip(ended["run"].to_list(), ended["ended_t_ns"].fill_null(0).to_list())))
    measures = pl.concat(frames)
    for task in tasks:
        sets = tuple((k, v) for k, v in task["set"].items())
        key = (task["experiment"], json.dumps(sets))
        group = groups.setdefault(key, Group(task["experiment"], sets))
        group.run_ids.append(task["run_id"])
        group.seeds.append(task["seed"])
    ordered = sorted(groups.values(), key=lambda g: (g.experiment, json.dumps(g.sets, sort_keys=True)))
    by_run = {row["run"]: row for row in measures.iter_rows(named=True)}
    end_ns = max(ends.values(), default=0)
    grid_ns = np.linspace(0, end_ns, GRID_POINTS).astype(np.int64)
    merged = {name: pl.concat(parts) for name, parts in events.items()}
    for group in ordered:
        for measure in agg.MEASURES:
            values = np.array([np.nan if by_run[r][measure] is None else by_run[r][measure] for r in group.run_ids], dtype=float)
            group.estimates[measure] = agg.bootstrap_mean(values, agg.stream(BOOTSTRAP_SEED, group.label, measure), resamples)
        for name, frame in merged.items():
            matrix = agg.cumulative_on_grid(frame, group.run_ids, grid_ns)
            group.curves[name] = agg.bootstrap_curve(matrix, agg.stream(BOOTSTRAP_SEED, group.label, "curve", name), resamples)
    labels = {r: g.label for g in ordered for r in g.run_ids}
    experiment = {t["run_id"]: t["experiment"] for t in tasks}
    seed = {t["run_id"]: t["seed"] for t in tasks}
    measures = measures.with_columns(
        pl.col("run").replace_strict(labels).alias("group"),
        pl.col("run").replace_strict(experiment).alias("experiment"),
        pl.col("run").replace_strict(seed, return_dtype=pl.Int64).alias("seed"),
    ).sort("group", "seed").select("group", "experiment", "seed", "run", *agg.MEASURES)
    return ordered, measures, failed, grid_ns / 1e9, left_out


def _num(value: float | None, digits: int = 3) -> str:
    return "–" if value is None else f"{value:.{digits}g}" if abs(value) < 1000 else f"{value:.0f}"


def render_markdown(groups: Sequence[Group], failed: int, resamples: int, left_out: Sequence[str] = ()) -> str:
    lines = [
        "# Sweep: means across seeds",
        "",
        f"Per group (experiment and `--set` values): the mean of each run's measure and its 95% bootstrap "
        f"confidence interval ({resamples} resamples, seeded). Measures as in `report.csv` of `mhbp report LOGS`.",
        "",
        "| group | runs | " + " | ".join(agg.MEASURES) + " |",
        "|---|---:|" + "---:|" * len(agg.MEASURES),
    ]
    for g in groups:
        cells = []
        for m in agg.MEASURES:
            e = g.estimates[m]
            cells.append("–" if e.mean is None else f"{_num(e.mean)} [{_num(e.low)}, {_num(e.high)}]")
        lines.append(f"| {g.label} | {len(g.run_ids)} | " + " | ".join(cells) + " |")
    lines += ["", f"Failed tasks left out: {failed}." if failed else "No task failed."]
    if left_out:
        lines += ["", f"Logs left out, incomplete or unreadable ({len(left_out)}):", *(f"- {line}" for line in left_out)]
    lines += ["",
              "![measures](sweep_measures.png)", "", "![curves](sweep_curves.png)", ""]
    return "\n".join(lines)


def render_aggregate_csv(groups: Sequence[Group]) -> str:
    buf = io.StringIO()
    keys = sorted({k for g in groups for k, _ in g.sets})
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["experiment", *keys, "measure", "runs", "mean", "ci_low", "ci_high"])
    for g in groups:
        values = dict(g.sets)
        for m in agg.MEASURES:
            e = g.estimates[m]
            writer.writerow([g.experiment, *(_text(values[k]) if k in values else "" for k in keys), m, e.n,
                             *("" if v is None else round(v, 6) for v in (e.mean, e.low, e.high))])
    return buf.getvalue()


def write_sweep_report(folders: Sequence[Path], out_dir: Path, *, resamples: int = agg.RESAMPLES) -> SweepReport:
    """Aggregate the sweep folders and write the report files into ``out_dir``."""
    # deferred: mhbp.sweep pulls in the recorder and MuJoCo, and bands matplotlib: only for a sweep report
    from mhbp.report import bands

    existing = next(p for p in (out_dir, *out_dir.parents) if p.exists())
    if not existing.is_dir():
        raise MhbpError(f"-o {out_dir}: {existing} is a file, not a folder", hint="give a folder for the report")
    groups, measures, failed, grid_s, left_out = build(folders, resamples=resamples)
    markdown = render_markdown(groups, failed, resamples, left_out)
    table = render_aggregate_csv(groups)
    runs_csv = measures.write_csv()
    out_dir.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".report-", dir=out_dir))
    try:
        (staging / "sweep.md").write_text(markdown, encoding="utf-8")
        (staging / "aggregate.csv").write_text(table, encoding="utf-8")
        (staging / "runs.csv").write_text(runs_csv, encoding="utf-8")
        bands.measures_plot(groups, staging / "sweep_measures.png")
        bands.curves_plot(groups, grid_s, staging / "sweep_curves.png")
        for name in OUTPUTS:
            os.replace(staging / name, out_dir / name)
    except BaseException as exc:
        if is_disk_full(exc):
            raise disk_full(out_dir) from None
        raise
    finally:
        for leftover in staging.iterdir():
            leftover.unlink()
        staging.rmdir()
    return SweepReport(out_dir=out_dir, files=[out_dir / n for n in OUTPUTS], groups=groups, measures=measures,
                       failed=failed, grid_s=grid_s, left_out=tuple(left_out))
