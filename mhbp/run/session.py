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

The step API, for a run whose extra engine is driven from outside (``mhbp.gym``): :meth:`Session.step`
runs the one loop (:meth:`Agent.loop`) up to the next tick of that engine and returns the
:class:`~mhbp.run.agent.Pause` (None once the loop has ended); at a pause that wants an action,
:meth:`Session.act` gives it; :meth:`Session.interrupt` ends a loop that is still going, as Ctrl-C
would. :meth:`Session.run` is the whole loop with no driver.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator, Iterable
from typing import Any, Protocol

from mhbp.body.controller import Controller
from mhbp.config.model import RunConfig
from mhbp.engines.memory import open_memory
from mhbp.ids import IdCounter
from mhbp.errors import ConfigError
from mhbp.run.agent import Agent, EventSink, Pause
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
        self._interrupted = False
        self._steps: Generator[Pause, None, AgentStats] | None = None
        self.pause: Pause | None = None
        """Where a stepped loop waits now (None before :meth:`step` and once the loop ended)."""
        self.loop_ended = False
        self._answered = False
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
            ids=ids, inputs=inputs, stop=self._stop_rule(stop), pace=pace, on_step=on_step,
        )
        self.task = task
        """The run's task environment (a driver reads its episodes; the engines never do)."""
        self.engines = dict(engines.extra)
        """The extra engines by their name in ``engines.extra``."""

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

    def _stop_rule(self, stop: Callable[[], bool] | None) -> Callable[[], bool]:
        if stop is None:
            return lambda: self._interrupted
        return lambda: self._interrupted or stop()

    def run(self) -> AgentStats:
        """Run the loop until the config's end or ``stop()``; then close with :meth:`end`."""
        if self._steps is not None:
            raise ConfigError("this session's loop is being stepped: go on with step(), or interrupt() it")
        self.loop_ended = True
        return self.agent.run()

    # ------------------------------------------------------------------ step API
    def step(self) -> Pause | None:
        """Run the loop up to the next tick of an engine driven from outside; None once it has ended
        (then close with :meth:`end`). A pause that wants an action needs :meth:`act` first."""
        if self.loop_ended:
            return None
        if self._steps is None:
            self._steps = self.agent.loop()
        elif self.pause is not None and self.pause.wants_action and not self._answered:
            raise ConfigError(f"engine '{self.pause.engine}' waits for an action at t={self.pause.t_ns / 1e9:.3f} s",
                              hint="give it with act(action) before stepping on")
        self._answered = False
        try:
            self.pause = next(self._steps)
        except StopIteration:
            self.pause, self.loop_ended = None, True
        return self.pause

    def act(self, action: int) -> None:
        """The action for the pause the loop waits at (which must want one)."""
        pause = self.pause
        if pause is None or not pause.wants_action:
            raise ConfigError("act(): the loop is not waiting for an action",
                              hint="act only at a pause whose wants_action is true (see step())")
        check = getattr(self.engines[pause.engine], "check_action", None)
        if check is not None:
            check(action)
        self.agent.give(pause.engine, pause.t_ns, action)
        self._answered = True

    def interrupt(self) -> AgentStats:
        """End the loop now, as Ctrl-C would (``RunEnded`` reason ``interrupted``; a loop that already
        ended keeps its reason); then close with :meth:`end`."""
        self._interrupted = True
        if self._steps is None and not self.loop_ended:
            self._steps = self.agent.loop()
        while not self.loop_ended:
            try:
                self.pause = next(self._steps)
            except StopIteration:
                self.pause, self.loop_ended = None, True
        return self.stats

    def ended_event(self) -> RunEnded:
        """The ``RunEnded`` of a loop that returned (completed or interrupted)."""
        return self.agent.ended_event()

    def end(self, index: int, ended: RunEnded) -> None:
        """Feed the closing ``RunEnded`` (log index ``index``) to the graph sink and observers, and sync it."""
        self.stats.count(ended)
        self.projector.process_event(index, ended)
        self.projector.sync()
