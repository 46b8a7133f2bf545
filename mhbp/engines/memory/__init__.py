"""What the engines read: the episode memory, behind one small interface with two backends.

``[decision] memory`` (or ``--memory``) chooses the backend:

* ``inproc`` (default): :class:`~mhbp.engines.memory.inproc.InProcessMemory`, the in-process
  projection of the events (``projections.episode_memory``), which needs no database;
* ``neo4j``: :class:`~mhbp.engines.memory.neo4j.Neo4jMemory`, the named queries of ``mhbp/cypher/`` on
  the live graph.

Both give the same answers in the same order, as the same typed records (re-exported here from
:mod:`projections.episode_memory.records`), so a recording is byte-identical either way. The
memory is fed every event the agent emits (``process_event``), and :meth:`EpisodeMemory.sync` is
called before the engines read: it makes the memory hold every event emitted so far.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from mhbp.engines.memory.base import MEMORY_KINDS, DecisionInputs, DecisionRequest, EpisodeMemory, check_kind
from mhbp.engines.memory.inproc import InProcessMemory
from mhbp.errors import ConfigError
from projections.episode_memory.records import (
    Action,
    ChainNode,
    Key,
    NextState,
    Path,
    PlanNodes,
    Reading,
    Reward,
    SearchRange,
    SimilarReadings,
    State,
)

__all__ = [
    "MEMORY_KINDS", "Action", "ChainNode", "DecisionInputs", "DecisionRequest", "EpisodeMemory", "InProcessMemory",
    "Key", "NextState", "Path", "PlanNodes", "Reading", "Reward", "SearchRange", "SimilarReadings", "State", "check_kind",
    "open_memory",
]


def open_memory(kind: str, *, window: int, graph: Any = None,
                sync: Callable[[], None] | None = None) -> EpisodeMemory:
    """The ``kind`` backend: ``inproc``, or ``neo4j`` over ``graph`` (a ``GraphReader``) with
    ``sync`` making the live graph catch up; ``window`` = ``decision.state_perceptions``."""
    check_kind(kind)
    if kind == "inproc":
        return InProcessMemory(window=window)
    if graph is None or sync is None:
        raise ConfigError("decision.memory = 'neo4j' needs the live graph", hint="record with the graph on, or use --memory inproc")
    from mhbp.engines.memory.neo4j import Neo4jMemory  # deferred: the graph layer is loaded only for a neo4j memory

    return Neo4jMemory(graph, sync, window=window)
