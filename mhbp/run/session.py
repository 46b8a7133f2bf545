"""One run of the agent, wired once: what ``mhbp record`` and ``mhbp replay`` share.

A :class:`Session` is built from the resolved config, the seed, the loaded body, the run header,
the external inputs and two sinks — the event writer (the log file, or replay's checking sink)
and the run's :class:`Memory` (the live graph it writes). It builds the controller, the id
counter and the :class:`~mhbp.run.agent.Agent` (which builds the engines and their episode
memory: ``decision.memory`` = ``inproc``, in-process, or ``neo4j``, this graph's reader with the
live projector's flush as its sync), and runs the loop; the caller closes the run with
:meth:`Session.end`.

The memory is the hook for another backend: ``record(..., memory=factory)`` and
``replay(..., memory=factory)`` take a :data:`MemoryFactory` in place of :func:`graph_memory`.

Observers watch a run without taking part in it: an object with ``on_event(index, event)`` is
called for every event after the live projector took it (the header first, ``RunEnded`` last;
a replay passes the logged header), one with ``on_physics_step(controller)`` after every MuJoCo
step (the controller then steps one at a time, which integrates exactly as one batched call).
Observers must not change the body, the graph or the loop; whatever they do, the events are the same.

Recording adds the log writer, Ctrl-C handling and pacing (:mod:`mhbp.run.record`); replay adds
the checking sink and the stop rule of a truncated or interrupted log (:mod:`mhbp.replay.run`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Protocol

from mhbp.body.controller import Controller
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError
from mhbp.graphdb.read import GraphReader
from mhbp.ids import IdCounter
from mhbp.run.agent import Agent, EventSink, LiveProjector
from mhbp.run.inputs import InputSource
from mhbp.run.stats import AgentStats
from projections.graph import GraphProjector
from projections.live import LiveGraph
from projections.project import RenamingProjector
from recorders.events import Event, RunEnded, RunStarted

__all__ = ["EventObserver", "Memory", "MemoryFactory", "Session", "StepObserver", "graph_memory"]


class EventObserver(Protocol):
    def on_event(self, index: int, event: Event) -> None: ...


class StepObserver(Protocol):
    def on_physics_step(self, controller: Controller) -> None: ...


@dataclass
class Memory:
    """What a run remembers into and recalls from: the live projector it feeds every event to,
    the reader its engines query, and how to empty it (``drop``)."""

    projector: LiveProjector
    reader: GraphReader
    drop: Callable[[], Any]


MemoryFactory = Callable[..., Memory]
"""How ``record``/``replay`` get a run's memory: called as ``factory(driver, database, run_id, key=key)``
(``key``: the graph key, None for the run id); :func:`graph_memory` is the default."""


def graph_memory(driver: Any, database: str, run_id: str, *, key: str | None = None) -> Memory:
    """The Neo4j graph of a run under graph key ``key`` (default: the run id), emptied first.

    With another ``key`` the header is renamed on its way to the graph (a replay's scratch
    namespace), while the events the agent produces keep ``run_id``."""
    key = run_id if key is None else key
    inner = GraphProjector(driver, database=database)
    inner.drop(key)  # a run starts from an empty graph (re-recording the same run id replaces it)
    projector: LiveProjector = inner if key == run_id else RenamingProjector(inner, key)
    return Memory(projector, GraphReader(driver, database, key), lambda: inner.drop(key))


def live_graph_memory(driver: Any, database: str, run_id: str) -> Memory:
    """The Neo4j graph of a recording, fed behind its log by a background thread
    (:class:`~projections.live.LiveGraph`; bind the log with ``memory.projector.attach(writer)``)."""
    inner = GraphProjector(driver, database=database)
    inner.drop(run_id)
    return Memory(LiveGraph(inner), GraphReader(driver, database, run_id), lambda: inner.drop(run_id))


def no_graph_memory(driver: Any, database: str, run_id: str, mode: str) -> Memory:
    """No live graph (``--graph after|none``): events go to the log only, a graph read is refused.
    A graph stored under the run id is dropped all the same (it would not match the new log)."""
    inner = GraphProjector(driver, database=database)
    inner.drop(run_id)
    return Memory(_NoGraph(), _NoGraphReader(run_id, mode), lambda: inner.drop(run_id))  # type: ignore[arg-type]


class _NoGraph:
    """The projector of a run without a live graph."""

    def attach(self, log: Any) -> None:
        return None

    def process_event(self, index: int, event: Event) -> None:
        return None

    def flush(self) -> None:
        return None

    sync = flush

    def close(self) -> None:
        return None


class _NoGraphReader:
    """Stands in for the graph reader when the run builds no live graph: any read is refused."""

    def __init__(self, run_id: str, mode: str) -> None:
        self.run_id = run_id
        self._mode = mode

    def query(self, name: str, **params: Any) -> list[dict[str, Any]]:
        raise ConfigError(
            f"an engine read the graph (query '{name}') but this recording builds it {self._mode!r}, not live",
            hint="record with --graph live, or with a memory that does not read Neo4j",
        )


class _Projecting:
    """The agent's projector: times the live projector (flushes may write Neo4j), then tells observers."""

    def __init__(self, inner: LiveProjector, observers: list[EventObserver]) -> None:
        self.inner = inner
        self.observers = observers
        self.seconds = 0.0
        self.flushes = 0

    def process_event(self, index: int, event: Event) -> None:
        start = time.perf_counter()
        self.inner.process_event(index, event)  # may flush when its batch fills
        self.seconds += time.perf_counter() - start
        for observer in self.observers:
            observer.on_event(index, event)

    def flush(self) -> None:
        start = time.perf_counter()
        self.inner.flush()
        self.seconds += time.perf_counter() - start
        self.flushes += 1


class Session:
    """One run: controller, engines and loop wired from (config, seed, body, header, inputs, sinks)."""

    def __init__(
        self,
        config: RunConfig,
        seed: int,
        body: Any,
        header: RunStarted,
        *,
        writer: EventSink,
        memory: Memory,
        inputs: InputSource | None = None,
        stop: Callable[[], bool] | None = None,
        pace: Callable[[int], None] | None = None,
        on_step: Callable[[AgentStats], None] | None = None,
        observers: Iterable[object] = (),
    ) -> None:
        observers = list(observers)
        for observer in observers:
            if not callable(getattr(observer, "on_event", None)) and not callable(getattr(observer, "on_physics_step", None)):
                raise TypeError(f"observer {observer!r} has neither on_event(index, event) nor on_physics_step(controller)")
        self.config, self.seed, self.header, self.memory = config, seed, header, memory
        self.controller = Controller(body, config)
        self.controller.step_observers.extend(o.on_physics_step for o in observers if callable(getattr(o, "on_physics_step", None)))
        self.projector = _Projecting(memory.projector, [o for o in observers if callable(getattr(o, "on_event", None))])
        # Building the agent builds the engines: a config or body they refuse (unknown motor, a
        # scripted task without its sites …) stops here, before the caller opens any file.
        self.agent = Agent(
            config=config, seed=seed, header=header, controller=self.controller, writer=writer,
            projector=self.projector, graph=memory.reader, ids=IdCounter(), inputs=inputs,
            stop=stop, pace=pace, on_step=on_step,
        )

    @property
    def stats(self) -> AgentStats:
        return self.agent.stats

    @property
    def time_ns(self) -> int:
        """Simulation time now."""
        return self.controller.time_ns

    @property
    def flush_seconds(self) -> float:
        """Wall time spent in the live projector (its Neo4j writes)."""
        return self.projector.seconds

    def run(self) -> AgentStats:
        """Run the loop until the config's end or ``stop()``; then close with :meth:`end`."""
        return self.agent.run()

    def ended_event(self) -> RunEnded:
        """The ``RunEnded`` of a loop that returned (completed or interrupted)."""
        return self.agent.ended_event()

    def end(self, index: int, ended: RunEnded) -> None:
        """Feed the closing ``RunEnded`` (log index ``index``) to the memory and observers, and flush."""
        self.stats.count(ended)
        self.projector.process_event(index, ended)
        self.projector.flush()
