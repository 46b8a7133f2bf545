"""What every projector offers, and the facts about events that all projectors share.

A projector turns the event log into a derived store (the Neo4j graph, Parquet tables). It is fed
events with their log index (header = 0) one at a time, buffers them, and applies the buffer in
:meth:`Projector.flush` together with its tracking position, so a projector stopped at any point
and fed the same log again ends in the same state. Events with an index at or below the stored
position are skipped.
"""

from __future__ import annotations

import json
from typing import Any, Protocol, runtime_checkable

from recorders.events import (
    SCHEMA_VERSION,
    Event,
    FeedbackGiven,
    MacroActionCreated,
    PerceptionRecorded,
    RunStarted,
    StateCreated,
)

from mhbp.errors import ConfigError, LogError, LogVersionError
from mhbp.ids import KEY_MAX, run_id_problem


@runtime_checkable
class Projector(Protocol):
    """The interface the recorder (live) and ``mhbp project`` (offline) drive."""

    handles: frozenset[str]
    """Event kinds it turns into data; other events only advance the position."""

    def process_event(self, index: int, event: Event) -> None:
        """Buffer one event; an index at or below the stored position is skipped."""

    def flush(self) -> None:
        """Apply the buffer, with the tracking position, atomically."""

    def position(self, run_id: str) -> int | None:
        """Index of the last applied event of ``run_id``, or None if never projected."""


class Readback(Protocol):
    """Backend-neutral read-back used by tests, the CLI and the benchmark."""

    def counts(self, run_id: str) -> dict[str, int]:
        """Number of items per event kind (``perception_recorded`` → Perception nodes / rows)."""

    def fingerprint(self, run_id: str) -> str:
        """Canonical SHA-256 of what the run's projection holds."""

    def drop(self, run_id: str) -> int:
        """Delete everything of ``run_id``; returns how many items (nodes or rows) went."""


NODE_KINDS: dict[str, str] = {
    RunStarted.KIND: "Run",
    MacroActionCreated.KIND: "Action",
    PerceptionRecorded.KIND: "Perception",
    FeedbackGiven.KIND: "Reward",
    StateCreated.KIND: "State",
}
"""Event kind → graph label of the node it creates (one node per event)."""

PARAMETER_PATHS: dict[str, tuple[str, str]] = {
    "BabblingDecreaseRate": ("babbling", "decrease_rate"),
    "PerceptionFocus": ("perception", "focus"),
    "BrainstormingPausing": ("brainstorm", "pausing"),
    "MacroActionMaxSize": ("brainstorm", "max_size"),
    "DecisionEngineStateNodes": ("decision", "state_perceptions"),
}
"""Thesis table 11 parameter name → (config section, field)."""

SEQUENCE_RELS = ("SEQUENCE", "SpecificSEQUENCE")
"""The relationship types ``graph.sequence_rel`` may name: the two chains the graph projector writes."""

HEADER_DEFAULTS: dict[tuple[str, str], Any] = {
    ("graph", "sequence_rel"): "SEQUENCE",
    ("graph", "created_rel"): False,
    ("graph", "generic_sequence"): False,
    ("babbling", "decrease_rate"): 0.0,
    ("perception", "focus"): [],
    ("brainstorm", "pausing"): 0.0,
    ("brainstorm", "max_size"): 8,
    ("decision", "state_perceptions"): 100,
}
"""What a run header without one of these config keys means: the run config's defaults (the
projections do not import the config; ``tests/projections/test_projection_logic.py`` holds them equal)."""


def canonical_json(value: Any) -> str:
    """Sorted keys, no spaces, floats via ``repr``, NaN refused: the same value gives the same text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def check_header(header: RunStarted, where: str) -> None:
    """Refuse a header written by a newer schema or with a run id unfit as a key and file name."""
    if not isinstance(header, RunStarted):
        raise LogError(f"{where}: the first event is {header.KIND!r}, not the run header 'run_started'")
    if header.schema_version > SCHEMA_VERSION:
        raise LogVersionError(
            f"{where}: the log has event schema version {header.schema_version}, newer than this mHBP "
            f"understands ({SCHEMA_VERSION}); nothing was projected",
            hint="upgrade mhbp to project this log",
        )
    if header.schema_version < 1:
        raise LogVersionError(f"{where}: the log has an invalid schema version {header.schema_version!r}")
    problem = run_id_problem(header.run_id, KEY_MAX)
    if problem is not None:
        raise LogError(f"{where}: run id {header.run_id!r} is not usable as a key: {problem}")


def check_sequence_rel(rel: Any, where: str) -> str:
    """``graph.sequence_rel`` if it names one of :data:`SEQUENCE_RELS`, else a :class:`ConfigError`
    (the one check of that setting: the projector and the Decision Engine both call it)."""
    if rel not in SEQUENCE_RELS:
        raise ConfigError(
            f"{where}: graph.sequence_rel is {rel!r}; it must be 'SEQUENCE' or 'SpecificSEQUENCE'"
        )
    return rel


def graph_options(config: dict[str, Any], where: str) -> tuple[str, bool, bool]:
    """``(sequence_rel, created_rel, generic_sequence)`` from a header's config dict, validated."""
    section = config.get("graph", {}) or {}
    rel = check_sequence_rel(section.get("sequence_rel", HEADER_DEFAULTS["graph", "sequence_rel"]), where)
    created = section.get("created_rel", HEADER_DEFAULTS["graph", "created_rel"])
    generic = section.get("generic_sequence", HEADER_DEFAULTS["graph", "generic_sequence"])
    for name, value in (("created_rel", created), ("generic_sequence", generic)):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: graph.{name} is {value!r}; it must be true or false")
    return rel, created, generic


def parameters(config: dict[str, Any]) -> list[dict[str, Any]]:
    """The table 11 parameters of a run, ``[{name, value}]`` in name order (defaults filled in)."""
    rows = []
    for name in sorted(PARAMETER_PATHS):
        section, field = PARAMETER_PATHS[name]
        value = (config.get(section) or {}).get(field, HEADER_DEFAULTS[section, field])
        if isinstance(value, tuple):
            value = list(value)
        rows.append({"name": name, "value": value})
    return rows
