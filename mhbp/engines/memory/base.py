"""The episode memory's interface: what a Decision cycle asks, what it gets, and the backends' names
(the package :mod:`mhbp.engines.memory` opens a backend).

Every answer is a typed record of :mod:`projections.episode_memory.records` (re-exported by
:mod:`mhbp.engines.memory`); a backend converts its own rows into them where they arrive.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import msgspec

from mhbp.errors import ConfigError, did_you_mean
from projections.episode_memory.records import (
    ChainNode,
    Key,
    Path,
    PlanNodes,
    Reading,
    SearchRange,
    SimilarReadings,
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
    """All a cycle reads to value its paths: similar States and their paths (the States and
    Actions of the plan it then chooses come from :meth:`EpisodeMemory.plan_nodes`)."""

    similar: tuple[int, ...] = ()
    paths: tuple[Path, ...] = ()
    """Best first (``decision_paths``), each with its next State's closing-action times."""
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

    def plan_nodes(self, state_ids: Sequence[int], action_ids: Sequence[int]) -> PlanNodes:
        """The given States and Actions (those it holds), by id: what a chosen plan expects after
        each step, and what it replays."""
        ...

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[ChainNode]:
        """The States and Rewards of the chain after ``(t_ns, node_id)`` in ``(t_ns, id)`` order (the
        transitions since a point: what the ``graph`` engine learns from)."""
        ...

    def action_count(self, direction: str | None = None) -> int: ...

    def action_at(self, offset: int, direction: str | None = None) -> Action | None:
        """The Action at ``offset`` in id order (of ``direction`` when given), or None."""
        ...

    def perception_names(self) -> int: ...

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        """What a Decision cycle reads to value its paths (Neo4j: in as few round trips as the data needs)."""
        ...


def check_kind(kind: str, where: str = "decision.memory") -> str:
    """``kind`` if it names a backend, else a :class:`~mhbp.errors.ConfigError` saying the choices."""
    if kind not in MEMORY_KINDS:
        raise ConfigError(
            f"{where} = {kind!r} is not a memory backend{did_you_mean(str(kind), MEMORY_KINDS)}",
            hint="use 'inproc' (in-process, no database needed) or 'neo4j' (query the live graph)",
        )
    return kind
