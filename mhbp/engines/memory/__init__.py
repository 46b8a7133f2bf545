"""What the engines read: the episode memory, behind one small interface with two backends.

``[decision] memory`` (or ``--memory``) chooses the backend:

* ``inproc`` (default): :class:`~mhbp.engines.memory.inproc.InProcessMemory`, the in-process
  projection of the events (``projections.memory``), which needs no database;
* ``neo4j``: :class:`~mhbp.engines.memory.neo4j.Neo4jMemory`, the named queries of ``mhbp/cypher/`` on
  the live graph, the Decision Engine's reads of a cycle in one statement.

Both give the same answers in the same order, so a recording is byte-identical either way. The
memory is fed every event the agent emits (``process_event``), and :meth:`EpisodeMemory.sync` is
called before the engines read: it makes the memory hold every event emitted so far.
"""

from __future__ import annotations

from typing import Any

from mhbp.engines.memory.base import MEMORY_KINDS, DecisionInputs, DecisionRequest, EpisodeMemory, check_kind
from mhbp.engines.memory.inproc import InProcessMemory
from mhbp.engines.memory.neo4j import Neo4jMemory
from mhbp.errors import ConfigError

__all__ = ["MEMORY_KINDS", "DecisionInputs", "DecisionRequest", "EpisodeMemory", "check_kind", "open_memory"]


def open_memory(kind: str, *, window: int, graph: Any = None, sync: Any = None) -> EpisodeMemory:
    """The ``kind`` backend: ``inproc``, or ``neo4j`` over ``graph`` (a ``GraphReader``) with
    ``sync`` making the live graph catch up; ``window`` = ``decision.state_perceptions``."""
    check_kind(kind)
    if kind == "inproc":
        return InProcessMemory(window=window)
    if graph is None or sync is None:
        raise ConfigError("decision.memory = 'neo4j' needs the live graph", hint="record with the graph on, or use --memory inproc")
    return Neo4jMemory(graph, sync, window=window)
