"""The agent loop: one deterministic schedule on simulation time for every engine.

The engines are built by :mod:`mhbp.run.engine_set`, their timers kept by :mod:`mhbp.run.timers`,
what happened counted in :mod:`mhbp.run.stats`; this module is the loop, its queues and plans.

Each loop step happens at one simulation instant ``now`` and always moves time forward:

1. external (tutor) input received since the previous step is applied (deterministic point);
2. due timers fire, in a fixed order: the task environment (``[task]``, :mod:`mhbp.tasks`: episode
   resets and checks), joint states, scripted tutor, babbling, brainstorm, Decision Engine, then
   the extra engines (the baseline's babbling and brainstorm timers are not coordinated with the
   Decision Engine, as in the thesis);
3. the controller executes one micro-action of the current macro-action (taking
   ``run.micro_action_seconds``), or, with nothing queued, the simulation advances to the next
   timer.

Every event goes to the log writer, then to the engines' episode memory, then to every extra
engine that has ``on_event(index, event)`` (the learner hook: a learner sees each event as it is
logged, and perceives through ``PerceptionRecorded`` and ``FeedbackGiven`` only), then the graph sink's
projector; the memory is synced (``EpisodeMemory.sync``) before any engine reads it (Decision
cycle, drift check, brainstorm pick), so what an engine sees after event *k* is the offline
projection of the first *k* events, whichever backend (``decision.memory``) serves it.

An extra engine may be driven from outside (``mhbp.gym``: a Gymnasium agent, Stable-Baselines3):
such an engine has ``wants_action(now) -> bool`` and ``choose(now, action) -> ActionChosen``. The
loop is then a generator (:meth:`Agent.loop`) that pauses at each of its ticks (:class:`Pause`, after
the task, joint-state … timers of that instant have fired, so a check at the decision instant counts
for the action before it); at a tick that wants an action the driver gives one (:meth:`Agent.give`),
which is logged as ``ActionChosen`` and carried out by the engine's tick. A replay gives the logged
actions back as inputs (:class:`~mhbp.run.inputs.ExternalAction`) and does not pause for them;
:meth:`Agent.run` is the same loop with no driver. A tick that wants an action nobody gave ends the
loop as ``interrupted`` when ``stop()`` says so (a driver that closed its run, the replay of such a
run), else it is an error.

Macro-actions wait in two queues, the Decision Engine's (a plan's first step, fallbacks) and
the timers' (baseline babbling and brainstorm); when both hold work the controller takes from
them in turn, one macro-action each, so neither starves the other. The steps of a plan run back
to back: after each one the memory is synced and ``drifted(expected)`` asked; on drift the
rest of the plan is dropped and the next cycle runs at the next Decision tick. A tick is skipped
while a plan runs or while the previous cycle's fallback macro-actions have not started yet. A timer does not add to its queue while ``MAX_PENDING``
macro-actions already wait there (it skips that tick), so the backlog stays bounded.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError
from mhbp.ids import IdCounter
from mhbp.run.engine_set import EngineSet
from mhbp.run.inputs import ExternalAction, InputSource
from mhbp.run.stats import AgentStats
from mhbp.run.timers import NS, ORDER, Timers, extra_timer, ns
from mhbp.run.tutor_protocol import TutorRejected, TutorReward
from recorders.events import (
    Event,
    InputRejected,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
    RunEnded,
    RunStarted,
)

if TYPE_CHECKING:
    import numpy as np

    from mhbp.body.controller import Controller
    from mhbp.tasks.environment import TaskEnvironment

__all__ = ["MAX_PENDING", "Agent", "AgentStats", "EventSink", "Pause", "Projector"]

MAX_PENDING = 3
"""Timer-made macro-actions that may wait for the controller before a timer skips its tick."""


@dataclass(frozen=True)
class Pause:
    """Where the loop waits for its driver: a tick of ``engine`` (its name in ``engines.extra``) at ``t_ns``."""

    engine: str
    t_ns: int
    wants_action: bool
    """Whether this tick decides: the driver must :meth:`Agent.give` an action before the loop goes on."""


class _Stopped(Exception):
    """``stop()`` said stop at a tick that waits for an action (see the module docstring)."""


class EventSink(Protocol):
    def write(self, event: Event) -> int: ...


class Projector(Protocol):
    """The graph sink's side of the loop (see :mod:`mhbp.run.graph_sink`)."""

    def process_event(self, index: int, event: Event) -> None: ...
    def sync(self) -> None: ...


@dataclass
class _Job:
    """A macro-action waiting for (or under) execution."""

    action_id: int
    calls: tuple[MicroCall, ...]
    engine: str
    next_index: int = 0
    plan: deque | None = None
    """For a plan step: the steps still to come after this one."""
    expected: dict[str, float] | None = None
    then_cycle: bool = False
    """Run a Decision cycle as soon as this job ends (per-cycle perception, experiment 5)."""


class Agent:
    """Runs engines and the controller on one simulation-time schedule (see the module doc).

    It builds nothing: the :class:`~mhbp.run.session.Session` hands it the episode memory, the
    engines, the task environment, the timers and the controller's random stream."""

    def __init__(
        self,
        *,
        config: RunConfig,
        header: RunStarted,
        controller: Controller,
        writer: EventSink,
        projector: Projector,
        memory: Any,
        engines: EngineSet,
        task: TaskEnvironment,
        timers: Timers,
        rng: np.random.Generator,
        ids: IdCounter,
        inputs: InputSource | None = None,
        stop: Callable[[], bool] | None = None,
        pace: Callable[[int], None] | None = None,
        on_step: Callable[[AgentStats], None] | None = None,
    ) -> None:
        self.config = config
        self.controller = controller
        self.writer = writer
        self.projector = projector
        self.memory = memory
        """The engines' episode memory (``mhbp.engines.memory``), fed every event, synced before reads."""
        self.ids = ids
        self.inputs = inputs
        self.stop = stop or (lambda: False)
        self.pace = pace
        self.on_step = on_step
        self.stats = AgentStats()
        self._advance_log = getattr(writer, "advance", None)
        self._exec_rng = rng
        """The controller's stream (the parameters of random micro-actions)."""

        self.babbling: Any = engines.babbling
        self.brainstorm: Any = engines.brainstorm
        self.understanding = engines.understanding
        self.decision: Any = engines.decision
        self.extra: list[tuple[str, Any]] = engines.extra
        self._learners: list[Callable[[int, Event], None]] = [
            engine.on_event for _, engine in self.extra if callable(getattr(engine, "on_event", None))
        ]
        """The extra engines' ``on_event(index, event)`` hooks, in ``engines.extra`` order."""
        self.task = task

        self._urgent: deque[_Job] = deque()
        self._timed: deque[_Job] = deque()
        self._current: _Job | None = None
        self._took_urgent = False
        self._started_since_state: list[int] = []
        self._plan_active = False
        self._cycle_waiting = False
        self._babble_interval = config.babbling.interval_seconds
        self._babble_due = ns(config.babbling.interval_seconds)
        """Without ``babbling.own_timer``: when it is next "time to Babble" for :meth:`_explore`."""
        self.timers = timers
        self._given: dict[str, tuple[int, int]] = {}
        """Engine name → (t_ns, action): an outside agent's action for that engine's tick at ``t_ns``."""
        self._emit_indexed(0, header)

    # ------------------------------------------------------------------ main loop
    def run(self, sim_seconds: float | None = None) -> AgentStats:
        """Run until ``sim_seconds`` (default ``run.sim_seconds``) or ``stop()``; returns the stats.

        :meth:`loop` with no driver. The caller closes the log with ``RunEnded`` (see :meth:`ended_event`)."""
        steps = self.loop(sim_seconds)
        while True:
            try:
                next(steps)
            except StopIteration as done:
                return done.value

    def loop(self, sim_seconds: float | None = None) -> Generator[Pause, None, AgentStats]:
        """The loop, pausing at every tick of an engine driven from outside (see the module docstring);
        returns the stats when it ends (``sim_seconds``, default ``run.sim_seconds``, or ``stop()``)."""
        end_ns = ns(self.config.run.sim_seconds if sim_seconds is None else sim_seconds)
        step_ns = max(1, ns(self.config.run.timestep))
        reason = "completed"
        try:
            while True:
                now = self.controller.time_ns
                if now >= end_ns:
                    break
                if self.stop():
                    reason = "interrupted"
                    break
                if self.pace is not None:
                    self.pace(now)
                self._apply_inputs(now)
                yield from self._fire_timers(now)
                if not self._execute_one():
                    target = self.timers.next_due(end_ns)
                    self.controller.advance(max(target - now, step_ns) / NS)
                    if self._advance_log is not None:
                        self._advance_log(self.controller.time_ns)
                self.stats.sim_ns = self.controller.time_ns
                if self.on_step is not None:
                    self.on_step(self.stats)
        except _Stopped:
            reason = "interrupted"
        self._drain_inputs()
        self.projector.sync()
        self.stats.ended = reason
        return self.stats

    def give(self, engine: str, t_ns: int, action: int) -> None:
        """The outside agent's ``action`` for the tick of ``engine`` at ``t_ns`` (the :class:`Pause` it answers)."""
        self._given[engine] = (t_ns, action)

    def ended_event(self) -> RunEnded:
        return RunEnded(t_ns=self.controller.time_ns, reason=self.stats.ended or "completed")

    # ------------------------------------------------------------------ events
    def _emit(self, event: Event) -> int:
        index = self.writer.write(event)
        self._emit_indexed(index, event)
        return index

    def _emit_indexed(self, index: int, event: Event) -> None:
        self.memory.process_event(index, event)
        for learner in self._learners:
            learner(index, event)
        self.projector.process_event(index, event)
        self.stats.count(event)

    def _emit_all(self, events: list[Event]) -> None:
        for event in events:
            self._emit(event)

    # ------------------------------------------------------------------ inputs
    def _drain_inputs(self) -> None:
        """At the end of the run: stop accepting input, then apply what is still queued, so a
        message that was acknowledged is in the log (at the final simulation time)."""
        close = getattr(self.inputs, "close", None)
        if close is not None:
            close()
        self._apply_inputs(self.controller.time_ns)

    def _apply_inputs(self, now: int) -> None:
        if self.inputs is None:
            return
        for item in self.inputs.poll(now):
            if isinstance(item, ExternalAction):  # a logged action: its engine's tick at ``t_ns`` takes it
                self._given[item.engine] = (item.t_ns, item.action)
            elif isinstance(item, TutorReward):
                self._emit(self.understanding.from_tutor(now, item.value, item.note))
            elif isinstance(item, TutorRejected):
                self._emit(InputRejected(t_ns=now, reason=item.reason, size=item.size, count=item.count))

    # ------------------------------------------------------------------ timers firing
    def _fire_timers(self, now: int) -> Generator[Pause, None, None]:
        for name in ORDER:
            if self.timers.is_due(name, now):
                getattr(self, f"_tick_{name}")(now)
        for name, engine in self.extra:
            if self.timers.is_due(extra_timer(name), now):
                yield from self._tick_extra(name, engine, now)

    def _tick_extra(self, name: str, engine: Any, now: int) -> Generator[Pause, None, None]:
        """An extra engine's tick: it may read the memory (synced first); a macro-action it makes
        waits in the timers' queue, any other event (e.g. an intrinsic reward) is logged at once.
        An engine driven from outside pauses the loop first, and takes its action when it decides."""
        self.timers.every(extra_timer(name), ns(self.config.engines.interval_seconds), now)
        if len(self._timed) >= MAX_PENDING:
            self.stats.skipped_ticks[name] += 1
            return
        self.memory.sync()
        wants = getattr(engine, "wants_action", None)
        if wants is not None:
            wanted = bool(wants(now))
            if not (wanted and self._given.get(name, (None,))[0] == now):  # a replayed action needs no driver
                yield Pause(name, now, wanted)
            if wanted:
                self._emit(engine.choose(now, self._take_action(name, now)))
        self._queue_action(list(engine.tick(now)), urgent=False)

    def _take_action(self, name: str, now: int) -> int:
        given = self._given.pop(name, None)
        if given is not None and given[0] == now:
            return given[1]
        if self.stop():
            raise _Stopped
        if given is not None:
            raise ConfigError(f"engine '{name}' was given an action for t={given[0] / NS:.3f} s, but its tick is at "
                              f"t={now / NS:.3f} s", hint="give each action at the pause it answers")
        raise ConfigError(f"engine '{name}' waits for an action at t={now / NS:.3f} s and nothing gives it one: "
                          "its actions come from an agent outside mHBP",
                          hint="drive the run through mhbp.gym (gymnasium.make(\"mhbp/ArmOverHead-v0\") after "
                               "'import mhbp.gym'), or replay its log")

    def _tick_task(self, now: int) -> None:
        self._emit_all(self.task.fire(now))
        self.timers.at("task", self.task.next_due())

    def _tick_joints(self, now: int) -> None:
        self._emit(self.controller.joint_states())
        self.timers.every("joints", ns(1.0 / self.config.run.joint_state_hz), now)

    def _tick_tutor(self, now: int) -> None:
        self._emit_all(self.understanding.scripted_check(now))
        self.timers.every("tutor", ns(self.config.tutor.interval_seconds), now)

    def _tick_babbling(self, now: int) -> None:
        if len(self._timed) >= MAX_PENDING:
            self.stats.skipped_ticks["babbling"] += 1
        elif self._queue_action(self.babbling.babble(now), urgent=False):
            self._babble_interval *= 1.0 + self.config.babbling.decrease_rate
        self.timers.after("babbling", ns(self._babble_interval), now)

    def _tick_brainstorm(self, now: int) -> None:
        b = self.config.brainstorm
        if len(self._timed) >= MAX_PENDING:
            self.stats.skipped_ticks["brainstorm"] += 1
            self.timers.after("brainstorm", ns(b.interval_seconds), now)
            return
        self.memory.sync()
        made = self._queue_action(self.brainstorm.brainstorm(now), urgent=False)
        self.timers.after("brainstorm", ns(b.interval_seconds + (b.pausing if made else 0.0)), now)

    def _tick_decision(self, now: int) -> None:
        self.timers.every("decision", ns(self.config.decision.interval_seconds), now)
        if self._plan_active or self._cycle_waiting or self._urgent:
            # a plan runs, or the previous cycle's fallback has not started yet: skip this tick
            self.stats.skipped_ticks["decision"] += 1
            return
        per_cycle = self.config.perception.per_cycle
        if per_cycle > 0:
            job = self._job_of(self.babbling.babble(now, direction="in", size=per_cycle))
            if job is not None:
                job.then_cycle = True
                self._cycle_waiting = True
                self._urgent.appendleft(job)
                return
        self._cycle(now)

    # ------------------------------------------------------------------ decision
    def _cycle(self, now: int) -> None:
        assert self.decision is not None
        self._cycle_waiting = False
        self.memory.sync()
        started = tuple(self._started_since_state)
        self._started_since_state.clear()
        result = self.decision.cycle(now, self.stats.cycles + 1, started)
        self._emit_all(result.events)
        undecided = result.outcome != "decide" or not result.plan
        if not undecided:
            steps = deque(result.plan)
            self._plan_active = True
            self._urgent.append(self._plan_job(steps))
            return
        self._fallback(now, result.outcome)

    def _fallback(self, now: int, outcome: str) -> None:
        """Act on an undecided cycle's outcome: ``perceive`` (an ``in`` babble, then exploration
        when ``explore_when_undecided``), ``brainstorm`` (or babble when it makes nothing),
        ``babble``; ``nothing`` does nothing."""
        if outcome == "perceive":
            self._fallback_babble(now, "in")
            if self.config.decision.explore_when_undecided:
                self._explore(now)
        elif outcome == "brainstorm":
            self._explore(now)
        elif outcome == "babble":
            self._fallback_babble(now, self._explore_direction())

    def _fallback_babble(self, now: int, direction: str | None) -> bool:
        """A babble the Decision Engine asked for (none when babbling is disabled)."""
        if not self.config.babbling.enabled:
            return False
        return self._queue_action(self.babbling.babble(now, direction=direction), urgent=True)

    def _plan_job(self, steps: deque) -> _Job:
        step = steps.popleft()
        return _Job(step.action_id, tuple(step.calls), "decision", plan=steps, expected=dict(step.expected))

    def _explore(self, now: int) -> None:
        """Brainstorm if memory holds two macro-actions, else babble — both ``out`` in the in/out mode
        (perceiving is the ``in`` babble's job there); without ``babbling.own_timer``, babble instead
        when it is "time to Babble" (``babbling.interval_seconds`` since this method last babbled);
        a disabled engine (``brainstorm.enabled`` / ``babbling.enabled`` false) is not asked."""
        made = False
        if self.config.brainstorm.enabled and not self._time_to_babble(now):
            self.memory.sync()
            made = self._queue_action(self.brainstorm.brainstorm(now, direction=self._explore_direction()), urgent=True)
        if not made and self._fallback_babble(now, self._explore_direction()) and not self.config.babbling.own_timer:
            self._babble_due = now + ns(self._babble_interval)
            self._babble_interval *= 1.0 + self.config.babbling.decrease_rate

    def _time_to_babble(self, now: int) -> bool:
        """Fig. 43's "no actions to brainstorm or time to Babble": only when babbling has no timer of its own."""
        b = self.config.babbling
        return not b.own_timer and b.enabled and b.interval_seconds > 0 and now >= self._babble_due

    def _explore_direction(self) -> str | None:
        return "out" if self.config.babbling.mode == "in_out" else None

    def _job_done(self, job: _Job, now: int) -> None:
        if job.plan is not None:
            self.stats.plan_steps_done += 1
            self.memory.sync()
            if self.decision.drifted(job.expected or {}):
                self.stats.drifts += 1
                self._plan_active = False
                return
            if job.plan:
                self._start(self._plan_job(job.plan))  # the plan's steps run back to back
                return
            self._plan_active = False
            after = getattr(self.decision, "after_plan", None)
            if after is not None:
                self._fallback(now, after() or "nothing")
            elif self.config.decision.explore_after_policy:
                self._explore(now)
        if job.then_cycle:
            self._cycle(self.controller.time_ns)

    # ------------------------------------------------------------------ execution
    def _queue_action(self, events: list[Event], *, urgent: bool) -> bool:
        job = self._job_of(events)
        if job is None:
            return False
        (self._urgent if urgent else self._timed).append(job)
        return True

    def _job_of(self, events: list[Event]) -> _Job | None:
        """Log an engine's events; the macro-action among them becomes a job."""
        job = None
        for event in events:
            self._emit(event)
            if isinstance(event, MacroActionCreated):
                job = _Job(event.action_id, event.calls, event.engine)
        return job

    def _execute_one(self) -> bool:
        """Execute the next enabled micro-action; False when nothing is queued."""
        while True:
            job = self._current
            if job is None:
                if self._urgent and (not self._timed or not self._took_urgent):
                    job, self._took_urgent = self._urgent.popleft(), True
                elif self._timed:
                    job, self._took_urgent = self._timed.popleft(), False
                else:
                    return False
                self._start(job)
            while job.next_index < len(job.calls) and not job.calls[job.next_index].enabled:
                job.next_index += 1
            if job.next_index < len(job.calls):
                self._run_call(job)
                job.next_index += 1
                if job.next_index >= len(job.calls):
                    self._finish(job)
                return True
            self._finish(job)  # nothing left to run: finish without spending time

    def _start(self, job: _Job) -> None:
        self._current = job
        self._started_since_state.append(job.action_id)

    def _finish(self, job: _Job) -> None:
        self._current = None
        self._job_done(job, self.controller.time_ns)

    def _run_call(self, job: _Job) -> None:
        call = job.calls[job.next_index]
        events = self.controller.execute(job.action_id, job.next_index, call, self._exec_rng, self.ids)
        for event in events:
            self._emit(event)
            if isinstance(event, MicroActionExecuted):
                self._emit_all(self.understanding.on_micro(event))
