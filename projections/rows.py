"""Event → row conversions shared by the graph and the table projectors (plain, JSON-able values)."""

from __future__ import annotations

from typing import Any

from recorders.events import (
    FeedbackGiven,
    MacroActionCreated,
    MicroCall,
    PerceptionRecorded,
    StateCreated,
    to_dict,
)

from mhbp.actions.source import render_source
from projections.base import canonical_json


def calls_json(calls: tuple[MicroCall, ...]) -> str:
    """The fig. 15 list of a macro-action as canonical JSON."""
    return canonical_json([{"function": c.function, "params": c.params, "enabled": c.enabled} for c in calls])


def action_row(e: MacroActionCreated) -> dict[str, Any]:
    return {
        "id": e.action_id,
        "t_ns": e.t_ns,
        "engine": e.engine,
        "calls": calls_json(e.calls),
        "source": render_source(e.calls),
        "parents": list(e.parents),
        "cost": float(e.cost),
        "direction": e.direction,
    }


def perception_row(e: PerceptionRecorded) -> dict[str, Any]:
    return {
        "id": e.perception_id,
        "t_ns": e.t_ns,
        "name": e.name,
        "value": float(e.value),
        "source": e.source,
        "action_id": e.action_id,
    }


def state_row(e: StateCreated) -> dict[str, Any]:
    names = sorted(e.values)
    return {
        "id": e.state_id,
        "t_ns": e.t_ns,
        "perception_ids": list(e.perception_ids),
        "names": names,
        "values": [float(e.values[n]) for n in names],
        "action_ids": list(e.action_ids),
    }


def reward_row(e: FeedbackGiven) -> dict[str, Any]:
    return {
        "id": e.reward_id,
        "t_ns": e.t_ns,
        "value": float(e.value),
        "source": e.source,
        "note": e.note,
        "action_id": e.action_id,
    }


def plain(event: Any) -> dict[str, Any]:
    """An event's payload as plain values (without the version field)."""
    data = to_dict(event)
    data.pop("v", None)
    return data
