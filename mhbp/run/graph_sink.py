"""The graph sink: where a run writes its Neo4j graph while it runs — or that it writes none.

The graph is a sink a run asks for, never a precondition: ``mhbp record --graph live`` asks for
:func:`live_graph_sink`, a replay with ``--memory neo4j`` for :func:`graph_sink` (a scratch graph
the engines read back), and everything else — ``--graph after|none``, a default replay, render,
export, sweeps and the learning benchmark — for :func:`no_graph_sink`, which needs no driver and
no server at all.

A :class:`GraphSink` is three things: the ``projector`` the run feeds every event to (with
``sync()``: "make the graph hold every event so far", called before an engine reads it and at the
end of the run), the ``reader`` the ``neo4j`` episode memory queries, and ``drop`` (empty it).

``record(..., graph_sink=factory)`` and ``replay(..., graph_sink=factory)`` take a
:data:`GraphSinkFactory` in place of the default: it is called as
``factory(driver, database, run_id, key=key)`` (``key``: the graph key, None for the run id).
A factory other than :func:`no_graph_sink` writes a graph, so the caller opens a driver for it (and
``record`` takes the run id's lease).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from mhbp.errors import ConfigError
from recorders.events import Event

__all__ = ["GraphSink", "GraphSinkFactory", "SinkProjector", "graph_sink", "live_graph_sink", "no_graph_sink"]


class SinkProjector(Protocol):
    """What a run feeds: every event with its log index, and ``sync()`` before a read."""

    def process_event(self, index: int, event: Event) -> None: ...
    def sync(self) -> None: ...


@dataclass
class GraphSink:
    """Where a run writes its graph: the projector it feeds every event to, the reader its
    ``neo4j`` episode memory queries, and how to empty it (``drop``)."""

    projector: SinkProjector
    reader: Any
    """A ``mhbp.graphdb.read.GraphReader`` on the graph (a refusing stand-in without a graph)."""
    drop: Callable[[], Any]
    writes_graph: bool = True
    """False for :func:`no_graph_sink`: nothing reaches Neo4j."""


GraphSinkFactory = Callable[..., GraphSink]
"""How ``record``/``replay`` get a run's graph sink: ``factory(driver, database, run_id, key=key)``."""


class _Synchronous:
    """A projector fed in the run's own thread: ``sync`` applies its buffer (``flush``) at once."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner

    def process_event(self, index: int, event: Event) -> None:
        self.inner.process_event(index, event)

    def sync(self) -> None:
        self.inner.flush()


def graph_sink(driver: Any, database: str, run_id: str, *, key: str | None = None) -> GraphSink:
    """The Neo4j graph of a run under graph key ``key`` (default: the run id), emptied first, written
    in the run's own thread (a replay's scratch graph).

    With another ``key`` the header is renamed on its way to the graph (a replay's scratch
    namespace), while the events the agent produces keep ``run_id``."""
    # deferred: the graph layer loads only for a run that writes a graph
    from mhbp.graphdb.read import GraphReader
    from projections.graph import GraphProjector
    from projections.project import RenamingProjector

    key = run_id if key is None else key
    inner = GraphProjector(driver, database=database)
    inner.drop(key)  # a run starts from an empty graph (re-recording the same run id replaces it)
    projector = _Synchronous(inner if key == run_id else RenamingProjector(inner, key))
    return GraphSink(projector, GraphReader(driver, database, key), lambda: inner.drop(key))


def live_graph_sink(driver: Any, database: str, run_id: str, *, key: str | None = None) -> GraphSink:
    """The Neo4j graph of a recording, fed behind its log by a background thread
    (:class:`~projections.live.LiveGraph`; bind the log with ``sink.projector.attach(writer)``)."""
    # deferred: the graph layer loads only for a run that writes a graph
    from mhbp.graphdb.read import GraphReader
    from projections.graph import GraphProjector
    from projections.live import LiveGraph

    if key is not None and key != run_id:
        raise ValueError("the live graph of a recording is stored under its run id")
    inner = GraphProjector(driver, database=database)
    inner.drop(run_id)
    return GraphSink(LiveGraph(inner), GraphReader(driver, database, run_id), lambda: inner.drop(run_id))


def no_graph_sink(driver: Any = None, database: str | None = None, run_id: str = "", *, key: str | None = None,
                  mode: str = "none") -> GraphSink:
    """No graph during the run (``--graph after|none``, a replay with the in-process memory): events
    go to the log (or the replay's check) only, and a graph read is refused. Needs no driver; a graph
    already stored under the run id is left alone (``--graph after`` replaces it after the run)."""
    return GraphSink(_NoGraph(), _NoGraphReader(run_id, mode), lambda: 0, writes_graph=False)


class _NoGraph:
    """The projector of a run without a graph."""

    def attach(self, log: Any) -> None:
        return None

    def process_event(self, index: int, event: Event) -> None:
        return None

    def sync(self) -> None:
        return None

    def close(self) -> None:
        return None


class _NoGraphReader:
    """Stands in for the graph reader when the run builds no graph: any read is refused."""

    def __init__(self, run_id: str, mode: str) -> None:
        self.run_id = run_id
        self._mode = mode

    def query(self, name: str, **params: Any) -> list[dict[str, Any]]:
        raise ConfigError(
            f"an engine read the graph (query '{name}') but this run builds it {self._mode!r}, not live",
            hint="record with --graph live (replay with --memory neo4j), or with engines that do not read Neo4j",
        )
