"""The table projector: events → Parquet tables with polars (the thesis's tabular form, fig. 51).

Layout of ``out_dir`` (many runs share it; every row also has a ``run`` and an ``index`` column)::

    <table>/<run>.parquet        one file per table and run: runs, actions, micro_actions,
                                 perceptions, feedback, states, decisions
    _positions/<run>.json        the tracking position {"run", "name": "tables", "position"}

Read all runs of a table with ``polars.scan_parquet(out_dir / "perceptions" / "*.parquet")``.
A flush rewrites each changed file through a temporary file and an atomic rename, then writes the
position the same way. A projector killed between the two leaves rows past the stored position;
they are cut off when the run is opened again, so a resumed projection equals a clean one.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import polars as pl
from recorders.events import (
    DecisionMade,
    Event,
    FeedbackGiven,
    MacroActionCreated,
    MicroActionExecuted,
    PerceptionRecorded,
    RunEnded,
    RunStarted,
    StateCreated,
)

from mhbp.errors import LogError
from mhbp.outputs import disk_full, is_disk_full
from projections.rows import action_row, perception_row, reward_row, state_row
from projections.table_schema import SCHEMAS, TABLE_KINDS
from projections.base import canonical_json, check_header

DEFAULT_BATCH_SIZE = 50_000


class TableProjector:
    """Projects events into Parquet files under ``out_dir``; implements ``Projector`` and ``Readback``."""

    handles = frozenset(TABLE_KINDS.values()) | {RunEnded.KIND}

    def __init__(self, out_dir: Path, batch_size: int = DEFAULT_BATCH_SIZE) -> None:
        self.out_dir = Path(out_dir)
        self.batch_size = batch_size
        self._run: str | None = None
        self._applied = -1
        self._seen = -1
        self._rows: dict[str, list[dict[str, Any]]] = {t: [] for t in SCHEMAS}
        self._ended: dict[str, Any] | None = None
        self._buffered = 0

    # ------------------------------------------------------------------ Projector protocol

    def process_event(self, index: int, event: Event) -> None:
        """Buffer one event as a table row; events at or below the stored position are skipped."""
        if isinstance(event, RunStarted):
            self._start_run(index, event)
        if self._run is None:
            raise LogError(f"event {index} ({event.KIND}) came before the run header")
        if index <= self._seen:
            return
        self._seen = index
        row = self._row(index, event)
        if row is None:
            return
        table, values = row
        if table == "ended":
            self._ended = values
        else:
            self._rows[table].append({"run": self._run, "index": index, "t_ns": event.t_ns, **values})
        self._buffered += 1
        if self._buffered >= self.batch_size:
            self.flush()

    def flush(self) -> None:
        """Rewrite the changed tables atomically, then the position."""
        run = self._run
        if run is None or self._seen == self._applied:
            return
        for table, rows in self._rows.items():
            path = self._path(table, run)
            if rows or not path.exists() or (table == "runs" and self._ended is not None):
                frame = self._existing(table, run, self._applied)
                if rows:
                    frame = pl.concat([frame, pl.DataFrame(rows, schema=SCHEMAS[table], orient="row")])
                if table == "runs" and self._ended is not None:
                    frame = frame.with_columns(**{k: pl.lit(v, dtype=SCHEMAS["runs"][k]) for k, v in self._ended.items()})
                _write_atomic(path, lambda tmp, f=frame: f.write_parquet(tmp))
        doc = {"run": run, "name": "tables", "position": self._seen}
        _write_atomic(self._position_path(run), lambda tmp: tmp.write_text(json.dumps(doc) + "\n"))
        self._applied = self._seen
        self._rows = {t: [] for t in SCHEMAS}
        self._ended = None
        self._buffered = 0

    def position(self, run_id: str) -> int | None:
        path = self._position_path(run_id)
        if not path.exists():
            return None
        try:
            return int(json.loads(path.read_text())["position"])
        except (ValueError, KeyError, TypeError) as exc:
            raise LogError(f"{path}: unreadable table projection position ({exc}); delete the run's tables and project again") from None

    # ------------------------------------------------------------------ Readback

    def counts(self, run_id: str) -> dict[str, int]:
        """Rows per event kind (``perception_recorded`` → rows of ``perceptions``)."""
        out = {}
        for table, kind in TABLE_KINDS.items():
            path = self._path(table, run_id)
            out[kind] = pl.scan_parquet(path).select(pl.len()).collect().item() if path.exists() else 0
        return out

    def fingerprint(self, run_id: str) -> str:
        """SHA-256 over every table's rows (``run`` column left out) in index order."""
        digest = hashlib.sha256()
        for table in sorted(SCHEMAS):
            path = self._path(table, run_id)
            if not path.exists():
                continue
            frame = pl.read_parquet(path).drop("run").sort("index")
            digest.update(f"T{table}\n".encode())
            for row in frame.iter_rows(named=True):
                digest.update(canonical_json(row).encode() + b"\n")
        return digest.hexdigest()

    def drop(self, run_id: str) -> int:
        """Delete the run's tables and position; returns the number of rows deleted."""
        rows = sum(self.counts(run_id).values())
        for table in SCHEMAS:
            self._path(table, run_id).unlink(missing_ok=True)
        self._position_path(run_id).unlink(missing_ok=True)
        if self._run == run_id:
            self._run = None
        return rows

    # ------------------------------------------------------------------ internals

    def _path(self, table: str, run_id: str) -> Path:
        return self.out_dir / table / f"{run_id}.parquet"

    def _position_path(self, run_id: str) -> Path:
        return self.out_dir / "_positions" / f"{run_id}.json"

    def _start_run(self, index: int, header: RunStarted) -> None:
        if self._run == header.run_id:
            return
        self.flush()
        check_header(header, f"run header of {header.run_id!r} (event {index})")
        self._run = header.run_id
        stored = self.position(header.run_id)
        self._applied = self._seen = -1 if stored is None else stored
        if stored is not None:
            self._cut_after(header.run_id, stored)

    def _cut_after(self, run_id: str, position: int) -> None:
        """Remove rows written past the stored position by a projector killed mid-flush."""
        for table in SCHEMAS:
            path = self._path(table, run_id)
            if not path.exists():
                continue
            frame = pl.read_parquet(path)
            stale = frame.filter(pl.col("index") > position).height
            if table == "runs":
                stale += frame.filter(pl.col("ended_index") > position).height
            if stale:
                fixed = self._existing(table, run_id, position)
                _write_atomic(path, lambda tmp, f=fixed: f.write_parquet(tmp))

    def _existing(self, table: str, run_id: str, position: int) -> pl.DataFrame:
        path = self._path(table, run_id)
        if not path.exists():
            return pl.DataFrame(schema=SCHEMAS[table])
        frame = pl.read_parquet(path).filter(pl.col("index") <= position)
        if table == "runs":
            late = pl.col("ended_index") > position
            frame = frame.with_columns(
                **{c: pl.when(late).then(None).otherwise(pl.col(c)) for c in ("ended_reason", "ended_t_ns", "ended_index")}
            )
        return frame

    @staticmethod
    def _row(index: int, e: Event) -> tuple[str, dict[str, Any]] | None:
        if isinstance(e, RunStarted):
            return "runs", {
                "experiment": e.experiment, "seed": e.seed, "body_name": e.body_name,
                "body_sha256": e.body_sha256, "schema_version": e.schema_version,
                "config": canonical_json(e.config), "versions": canonical_json(e.versions),
                "ended_reason": None, "ended_t_ns": None, "ended_index": None,
            }
        if isinstance(e, RunEnded):
            return "ended", {"ended_reason": e.reason, "ended_t_ns": e.t_ns, "ended_index": index}
        if isinstance(e, MacroActionCreated):
            row = action_row(e)
            return "actions", {**_no_t(row), "n_calls": len(e.calls)}
        if isinstance(e, MicroActionExecuted):
            return "micro_actions", {
                "action_id": e.action_id, "call_index": e.index, "function": e.function,
                "params": canonical_json(e.params), "direction": e.direction, "joint": e.joint,
                "commanded": e.commanded, "applied": e.applied, "pain": e.pain,
            }
        if isinstance(e, PerceptionRecorded):
            return "perceptions", _no_t(perception_row(e))
        if isinstance(e, FeedbackGiven):
            return "feedback", _no_t(reward_row(e))
        if isinstance(e, StateCreated):
            return "states", _no_t(state_row(e))
        if isinstance(e, DecisionMade):
            path = e.candidates[e.chosen] if e.chosen is not None and 0 <= e.chosen < len(e.candidates) else None
            return "decisions", {
                "cycle": e.cycle, "state_id": e.state_id, "outcome": e.outcome, "reason": e.reason,
                "n_similar": len(e.similar_states), "n_candidates": len(e.candidates),
                "best_value": e.best_value, "chosen": e.chosen, "similar_states": list(e.similar_states),
                "chosen_value": None if path is None else path.value,
                "chosen_node_ids": None if path is None else list(path.node_ids),
                "chosen_action_ids": None if path is None else list(path.action_ids),
            }
        return None


def _no_t(row: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in row.items() if k != "t_ns"}


def _write_atomic(path: Path, write: Any) -> None:
    """Write through ``<name>.tmp`` in the same folder, fsync, then rename over ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        write(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if is_disk_full(exc):
            raise disk_full(path) from None
        raise
