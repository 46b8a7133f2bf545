"""Runs for ``mhbp report``: Parquet tables of the table projector, or logs projected into them."""

from __future__ import annotations

import json
from pathlib import Path

import polars as pl

from mhbp.report.figures import RunTables
from mhbp.config.experiments import load_config
from mhbp.config.model import RunConfig
from mhbp.config.schema import config_from_dict
from mhbp.errors import ConfigError, LogError, MhbpError
from projections.project import project_log
from projections.tables import TableProjector

_DECISION_COLUMNS = ("t_ns", "cycle", "outcome", "best_value", "n_similar", "n_candidates")
_FEEDBACK_COLUMNS = ("t_ns", "value", "source")
_MICRO_COLUMNS = ("t_ns", "pain")
_EMPTY = {
    "decisions": {"t_ns": pl.Int64, "cycle": pl.Int64, "outcome": pl.String, "best_value": pl.Float64,
                  "n_similar": pl.Int64, "n_candidates": pl.Int64},
    "feedback": {"t_ns": pl.Int64, "value": pl.Float64, "source": pl.String},
    "micro_actions": {"t_ns": pl.Int64, "pain": pl.Boolean},
}


def load_runs(path: Path, scratch: Path) -> list[RunTables]:
    """Every run in ``path``: an ``.mcap`` log (projected into ``scratch`` first) or a tables folder."""
    path = Path(path)
    if path.is_dir():
        if not (path / "runs").is_dir():
            raise MhbpError(
                f"{path}: not a folder of Parquet tables (no runs/ inside)",
                hint="give .mcap logs, or the folder written by `mhbp project LOG --tables DIR`",
            )
        run_ids = sorted(p.stem for p in (path / "runs").glob("*.parquet"))
        if not run_ids:
            raise MhbpError(f"{path}: the tables folder holds no run")
        return [read_run(path, run_id) for run_id in run_ids]
    if not path.exists():
        raise LogError(f"{path}: no such log file or tables folder")
    if path.suffix != ".mcap":
        raise MhbpError(f"{path}: not an .mcap log or a tables folder", hint="give .mcap logs or tables folders")
    scratch.mkdir(parents=True, exist_ok=True)
    try:
        result = project_log(path, {"tables": TableProjector(scratch)})
    except MhbpError as exc:
        if str(path) in exc.message:
            raise
        raise type(exc)(f"{path}: {exc.message}", hint=exc.hint) from None
    run = read_run(scratch, result.run_id)
    if not result.status.complete:
        run.log_status = result.status.message
    return [run]


def _table(folder: Path, table: str, run_id: str, columns: tuple[str, ...]) -> pl.DataFrame:
    file = folder / table / f"{run_id}.parquet"
    if not file.exists():
        return pl.DataFrame(schema=_EMPTY[table])
    return pl.read_parquet(file, columns=list(columns)).sort("t_ns", maintain_order=True)


def _thesis_result(config: RunConfig) -> str:
    """The header's thesis result; for an older header without one, the shipped experiment's."""
    if config.thesis_result:
        return config.thesis_result
    try:
        return load_config(config.experiment).thesis_result
    except ConfigError:
        return ""


def read_run(folder: Path, run_id: str) -> RunTables:
    """One run's tables from a table-projector folder."""
    runs = pl.read_parquet(folder / "runs" / f"{run_id}.parquet")
    if runs.height != 1:
        raise MhbpError(f"{folder}/runs/{run_id}.parquet: expected one run header row, found {runs.height}")
    head = runs.row(0, named=True)
    where = f"{folder}/runs/{run_id}.parquet: config"
    try:
        data = json.loads(head["config"])
    except (TypeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{where} is not valid JSON: {exc}") from None
    config = config_from_dict(data, where=where)
    decisions = _table(folder, "decisions", run_id, _DECISION_COLUMNS)
    feedback = _table(folder, "feedback", run_id, _FEEDBACK_COLUMNS)
    micro = _table(folder, "micro_actions", run_id, _MICRO_COLUMNS)
    end_ns = head.get("ended_t_ns")
    if end_ns is None:
        end_ns = max((int(f["t_ns"].max()) for f in (decisions, feedback, micro) if f.height), default=0)
    if not config.thesis_result:
        config = config_from_dict({**config.to_dict(), "thesis_result": _thesis_result(config)}, where=where)
    return RunTables(
        run_id=run_id,
        experiment=str(head["experiment"]),
        seed=int(head["seed"]),
        config=config,
        decisions=decisions,
        feedback=feedback,
        micro=micro,
        end_ns=int(end_ns),
        source=str(folder),
    )
