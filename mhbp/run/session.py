"""One run of the agent, wired once: what ``mhbp record`` and ``mhbp replay`` share.

A :class:`Session` is built from the resolved config, the seed, the loaded body, the run header,
the external inputs and two sinks — the event writer (the log file, or replay's checking sink)
and the run's :class:`~mhbp.run.graph_sink.GraphSink` (the graph it writes, or none). It is the one
place a run is wired: it builds the controller, the id counter, the engines' episode memory
(``decision.memory`` = ``inproc``, in-process, or ``neo4j``: the graph sink's reader, synced through
its projector), the engines (:func:`~mhbp.run.engine_set.build_engines`, each with its own
stream), the task environment (``[task]``), the timers and the controller's random stream, and hands
them to the :class:`~mhbp.run.agent.Agent`, which only runs the loop; the caller closes the run
with :meth:`Session.end`.

Observers watch a run without taking part in it: an object with ``on_event(index, event)`` is
called for every event after the graph sink took it (the header first, ``RunEnded`` last;
a replay passes the logged header), one with ``on_physics_step(controller)`` after every MuJoCo
step (the controller then steps one at a time, which integrates exactly as one batched call).
Observers must not change the body, the graph or the loop; whatever they do, the events are the same.

Recording adds the log writer, Ctrl-C handling and pacing (:mod:`mhbp.run.record`); replay adds
the checking sink and the stop rule of a truncated or interrupted log (:mod:`mhbp.replay.run`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any, Protocol

from mhbp.body.controller import Controller
from mhbp.config.model import RunConfig
from mhbp.engines.memory import open_memory
from mhbp.ids import IdCounter
from mhbp.run.agent import Agent, EventSink
from mhbp.run.engine_set import build_engines
from mhbp.run.graph_sink import GraphSink, SinkProjector
from mhbp.run.inputs import InputSource
from mhbp.run.stats import AgentStats
from mhbp.run.timers import Timers
from mhbp.seeding import named_stream
from mhbp.tasks.environment import TaskEnvironment
from recorders.events import Event, RunEnded, RunStarted

__all__ = ["EventObserver", "Session", "StepObserver"]


class EventObserver(Protocol):
    def on_event(self, index: int, event: Event) -> None: ...


class StepObserver(Protocol):
    def on_physics_step(self, controller: Controller) -> None: ...


class _Projecting:
    """The agent's projector: times the graph sink's projector (its syncs may write Neo4j), then tells observers."""

    def __init__(self, inner: SinkProjector, observers: list[EventObserver]) -> None:
        self.inner = inner
        self.observers = observers
        self.seconds = 0.0
        self.syncs = 0

    def process_event(self, index: int, event: Event) -> None:
        start = time.perf_counter()
        self.inner.process_event(index, event)  # may flush when its batch fills
        self.seconds += time.perf_counter() - start
        for observer in self.observers:
            observer.on_event(index, event)

    def sync(self) -> None:
        start = time.perf_counter()
        self.inner.sync()
        self.seconds += time.perf_counter() - start
        self.syncs += 1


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
        graph_sink: GraphSink,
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
        self.config, self.seed, self.header, self.graph_sink = config, seed, header, graph_sink
        self.controller = Controller(body, config)
        self.controller.step_observers.extend(o.on_physics_step for o in observers if callable(getattr(o, "on_physics_step", None)))
        self.projector = _Projecting(graph_sink.projector, [o for o in observers if callable(getattr(o, "on_event", None))])
        ids = IdCounter()
        memory = open_memory(config.decision.memory, window=config.decision.state_perceptions,
                             graph=graph_sink.reader if graph_sink.writes_graph else None, sync=self.projector.sync)
        # Building the engines and the task checks the config against the body: a config or body
        # they refuse (unknown motor, a scripted task without its sites …) stops here, before the
        # caller opens any file.
        engines = build_engines(config, seed, self.controller, ids, memory)
        task = TaskEnvironment(config, seed, self.controller, ids, engines.understanding.from_task)
        timers = Timers(config, decision=engines.decision is not None, extra=config.engines.extra)
        self.agent = Agent(
            config=config, header=header, controller=self.controller, writer=writer, projector=self.projector,
            memory=memory, engines=engines, task=task, timers=timers, rng=named_stream(seed, "controller"),
            ids=ids, inputs=inputs, stop=stop, pace=pace, on_step=on_step,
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
        """Wall time spent in the graph sink's projector (its Neo4j writes and syncs)."""
        return self.projector.seconds

    def run(self) -> AgentStats:
        """Run the loop until the config's end or ``stop()``; then close with :meth:`end`."""
        return self.agent.run()

    def ended_event(self) -> RunEnded:
        """The ``RunEnded`` of a loop that returned (completed or interrupted)."""
        return self.agent.ended_event()

    def end(self, index: int, ended: RunEnded) -> None:
        """Feed the closing ``RunEnded`` (log index ``index``) to the graph sink and observers, and sync it."""
        self.stats.count(ended)
        self.projector.process_event(index, ended)
        self.projector.sync()
