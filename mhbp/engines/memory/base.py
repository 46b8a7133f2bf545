"""The episode memory's interface: what a Decision cycle asks, what it gets, and the backends' names
(the package :mod:`mhbp.engines.memory` opens a backend)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

from mhbp.errors import ConfigError, did_you_mean
from recorders.events import Event

MEMORY_KINDS = ("inproc", "neo4j")
"""The ``decision.memory`` / ``--memory`` choices; the first is the default."""


@dataclass(frozen=True)
class DecisionRequest:
    """What a Decision cycle asks its memory for (everything but the newest readings)."""

    current: list[dict[str, Any]]
    """``{name, value, lo, hi}`` per current perception name (``similarity.search_ranges``)."""
    threshold: float
    exclude: list[int]
    """Ids of the readings that give the current values."""
    limit: int
    """At most this many similar readings are clustered."""
    window_ns: int
    min_names: int
    max_similar: int
    state_id: int
    """The cycle's new State (never one of its similar States)."""
    rel_filter: str
    max_hops: int
    cost_per_step: float
    max_paths: int


@dataclass
class DecisionInputs:
    """All a cycle reads: similar States, path rows, and what the paths' plans need."""

    similar: list[int]
    paths: list[dict[str, Any]] = field(default_factory=list)
    """``decision_paths`` rows, best first."""
    state_values: dict[int, dict[str, Any]] = field(default_factory=dict)
    """``{id, names, values}`` of every State on a path (and each path's next State)."""
    actions: dict[int, dict[str, Any]] = field(default_factory=dict)
    """``{id, calls, cost, direction, t_ns}`` of every Action a path may replay."""
    action_count: int = 0
    """Actions in memory, counted up to 2 (enough to brainstorm?)."""


@runtime_checkable
class EpisodeMemory(Protocol):
    """The reads of the engines; each answers what the ``mhbp/cypher/`` statement of its name does."""

    run_id: str | None

    def process_event(self, index: int, event: Event) -> None:
        """Take one emitted event (the in-process memory applies it; Neo4j keeps the newest readings)."""

    def sync(self) -> None:
        """Make the memory hold every event emitted so far (Neo4j: the live projector catches up)."""

    def current_perceptions(self, limit: int) -> list[dict[str, Any]]: ...

    def similar_readings(self, current: list[dict[str, Any]], threshold: float, exclude: list[int],
                         limit: int) -> dict[str, list]: ...

    def states_after(self, points: list[dict[str, Any]]) -> list[dict[str, Any]]: ...

    def paths(self, starts: list[dict[str, Any]], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[dict[str, Any]]: ...

    def state_values(self, ids: list[int]) -> list[dict[str, Any]]: ...

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[dict[str, Any]]:
        """The States and Rewards of the chain after ``(t_ns, node_id)`` in ``(t_ns, id)`` order (the
        transitions since a point: what the ``graph`` engine learns from)."""
        ...

    def actions(self, ids: list[int]) -> list[dict[str, Any]]: ...

    def action_count(self, direction: str | None = None) -> int: ...

    def action_at(self, offset: int, direction: str | None = None) -> dict[str, Any] | None: ...

    def perception_names(self) -> int: ...

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        """Everything a Decision cycle reads (Neo4j: in one round trip)."""
        ...


def check_kind(kind: str, where: str = "decision.memory") -> str:
    """``kind`` if it names a backend, else a :class:`~mhbp.errors.ConfigError` saying the choices."""
    if kind not in MEMORY_KINDS:
        raise ConfigError(
            f"{where} = {kind!r} is not a memory backend{did_you_mean(str(kind), MEMORY_KINDS)}",
            hint="use 'inproc' (in-process, no database needed) or 'neo4j' (query the live graph)",
        )
    return kind
