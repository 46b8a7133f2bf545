"""Columns of the Parquet tables (thesis fig. 51) and the event kind each table holds."""

from __future__ import annotations

import polars as pl

I64, F64, STR, BOOL = pl.Int64, pl.Float64, pl.String, pl.Boolean

COMMON = {"run": STR, "index": I64, "t_ns": I64}

SCHEMAS: dict[str, dict[str, pl.DataType]] = {
    "runs": {**COMMON, "experiment": STR, "seed": I64, "body_name": STR, "body_sha256": STR,
             "schema_version": I64, "config": STR, "versions": STR,
             "ended_reason": STR, "ended_t_ns": I64, "ended_index": I64},
    "actions": {**COMMON, "id": I64, "engine": STR, "calls": STR, "source": STR,
                "parents": pl.List(I64), "cost": F64, "direction": STR, "n_calls": I64},
    "micro_actions": {**COMMON, "action_id": I64, "call_index": I64, "function": STR, "params": STR,
                      "direction": STR, "joint": STR, "commanded": F64, "applied": F64, "pain": BOOL},
    "perceptions": {**COMMON, "id": I64, "name": STR, "value": F64, "source": STR, "action_id": I64},
    "feedback": {**COMMON, "id": I64, "value": F64, "source": STR, "note": STR, "action_id": I64},
    "states": {**COMMON, "id": I64, "perception_ids": pl.List(I64), "names": pl.List(STR),
               "values": pl.List(F64), "action_ids": pl.List(I64)},
    "decisions": {**COMMON, "cycle": I64, "state_id": I64, "outcome": STR, "reason": STR,
                  "n_similar": I64, "n_candidates": I64, "best_value": F64, "chosen": I64,
                  "similar_states": pl.List(I64), "chosen_value": F64, "chosen_node_ids": pl.List(I64),
                  "chosen_action_ids": pl.List(I64)},
}
"""Table name → column name → polars type. Every row carries its run and its event index."""

TABLE_KINDS: dict[str, str] = {
    "runs": "run_started",
    "actions": "macro_action_created",
    "micro_actions": "micro_action_executed",
    "perceptions": "perception_recorded",
    "feedback": "feedback_given",
    "states": "state_created",
    "decisions": "decision_made",
}
"""Table name → the event kind whose events are its rows."""
