"""The episode memory's interface: what a Decision cycle asks, what it gets, and the backends' names
(the package :mod:`mhbp.engines.memory` opens a backend).

Every answer is a typed record of :mod:`projections.episode_memory.records` (re-exported by
:mod:`mhbp.engines.memory`); a backend converts its own rows into them where they arrive.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol, runtime_checkable

import msgspec

from mhbp.errors import ConfigError, did_you_mean
from projections.episode_memory.records import (
    Action,
    ChainNode,
    Key,
    Path,
    Reading,
    SearchRange,
    SimilarReadings,
    State,
)
from recorders.events import Event

MEMORY_KINDS = ("inproc", "neo4j")
"""The ``decision.memory`` / ``--memory`` choices; the first is the default."""


class DecisionRequest(msgspec.Struct, frozen=True):
    """What a Decision cycle asks its memory for (everything but the newest readings)."""

    current: tuple[SearchRange, ...]
    """One range per current perception name (``similarity.search_ranges``)."""
    threshold: float
    exclude: tuple[int, ...]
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


class DecisionInputs(msgspec.Struct, frozen=True):
    """All a cycle reads: similar States, their paths, and what the paths' plans need."""

    similar: tuple[int, ...] = ()
    paths: tuple[Path, ...] = ()
    """Best first (``decision_paths``)."""
    states: Mapping[int, State] = msgspec.field(default_factory=dict)
    """Every State on a path after its start, and each path's next State, by id."""
    actions: Mapping[int, Action] = msgspec.field(default_factory=dict)
    """Every Action a path may replay (and each next State's), by id."""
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

    def current_perceptions(self, limit: int) -> list[Reading]:
        """The newest ``limit`` readings, newest first (``getCurrentState``)."""
        ...

    def similar_readings(self, current: Sequence[SearchRange], threshold: float, exclude: Sequence[int],
                         limit: int) -> SimilarReadings:
        """Past readings of the ranges' names within ``threshold`` of their values, without
        ``exclude``, newest first, at most ``limit``."""
        ...

    def states_after(self, points: Sequence[Key]) -> list[int | None]:
        """For each point ``(t_ns, id)`` the id of the first State strictly after it, or None."""
        ...

    def paths(self, starts: Sequence[int], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[Path]:
        """Forward paths along the chain from the start States to Rewards, best first."""
        ...

    def state_values(self, ids: Sequence[int]) -> list[State]:
        """The given States (each once), by id."""
        ...

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[ChainNode]:
        """The States and Rewards of the chain after ``(t_ns, node_id)`` in ``(t_ns, id)`` order (the
        transitions since a point: what the ``graph`` engine learns from)."""
        ...

    def actions(self, ids: Sequence[int]) -> list[Action]:
        """The given Actions (each once), by id."""
        ...

    def action_count(self, direction: str | None = None) -> int: ...

    def action_at(self, offset: int, direction: str | None = None) -> Action | None:
        """The Action at ``offset`` in id order (of ``direction`` when given), or None."""
        ...

    def perception_names(self) -> int: ...

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        """Everything a Decision cycle reads (Neo4j: in as few round trips as the data needs)."""
        ...


def check_kind(kind: str, where: str = "decision.memory") -> str:
    """``kind`` if it names a backend, else a :class:`~mhbp.errors.ConfigError` saying the choices."""
    if kind not in MEMORY_KINDS:
        raise ConfigError(
            f"{where} = {kind!r} is not a memory backend{did_you_mean(str(kind), MEMORY_KINDS)}",
            hint="use 'inproc' (in-process, no database needed) or 'neo4j' (query the live graph)",
        )
    return kind
