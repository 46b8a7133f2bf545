"""A toy right arm for the learners' unit tests: the controller's position memory without physics.

It runs a learner the way the Agent does (ticks every 0.5 s, one call per 0.25 s, ``on_event``
for every event, a check every second before a tick at the same instant, a reset every 20 s to
one of a few low poses), so the learners' pure logic can be tested without MuJoCo. The task
holds when ``RArmShx`` is at most ``-0.8`` (raised); the real arm-over-head task is tested with
the real body elsewhere.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace
from types import SimpleNamespace
from typing import Any

import numpy as np

from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext
from mhbp.engines.learners.arm import RIGHT_ARM
from mhbp.ids import IdCounter
from recorders.events import Event, FeedbackGiven, MacroActionCreated, PerceptionRecorded

RANGES = {"RArmUsy": (-1.96, 1.96), "RArmShx": (-1.57, 1.57), "RArmEly": (0.0, 3.14),
          "RArmElx": (-2.35, 0.0), "RArmUwy": (-1.57, 1.57), "RArmMwx": (-1.18, 1.18)}
POSES = ((0.0, 0.6, 0.5, -0.5, 0.0, 0.0), (0.4, 0.3, 1.0, -1.0, 0.2, 0.0),
         (-0.4, 0.9, 0.2, -0.2, 0.0, 0.3), (0.2, 0.0, 1.5, -1.5, -0.2, -0.3))
TICK_NS, CALL_NS, CHECK_NS, EPISODE_NS = 500_000_000, 250_000_000, 1_000_000_000, 20_000_000_000


def holds(memory: dict[str, float]) -> bool:
    return memory["RArmShx"] <= -0.8


def config() -> RunConfig:
    base = RunConfig()
    ma = replace(base.micro_actions, f0007_keeps_position=True, f0007_perceives=True,
                 out_motors=RIGHT_ARM, in_motors=RIGHT_ARM)
    return replace(base, micro_actions=ma)


def context(seed: int, settings: Any = None, run_config: RunConfig | None = None) -> EngineContext:
    body = SimpleNamespace(ranges=dict(RANGES))
    return EngineContext(config=run_config or config(), rng=np.random.default_rng(seed),
                         body=body, ids=IdCounter(), settings=settings)  # type: ignore[arg-type]


@dataclass
class ToyRun:
    engine: Any
    seed: int = 0
    memory: dict[str, float] = field(default_factory=lambda: {j: 0.0 for j in RIGHT_ARM})
    macros: list[MacroActionCreated] = field(default_factory=list)
    episodes: list[list[bool]] = field(default_factory=list)
    """Per episode, whether the task held at each check."""

    def emit(self, event: Event) -> None:
        self.engine.on_event(0, event)

    def run(self, seconds: float) -> ToyRun:
        order = np.random.default_rng(self.seed).permutation(len(POSES))
        queue: deque = deque()
        ids = self.engine.ctx.ids
        for t in range(0, int(seconds * 1e9) + 1, CALL_NS):
            if t % CHECK_NS == 0 and t > 0 and self.episodes:
                ok = holds(self.memory)
                self.episodes[-1].append(ok)
                if ok:
                    self.emit(FeedbackGiven(t_ns=t, reward_id=ids.next(), value=10.0, source="task"))
            if t % EPISODE_NS == 0:
                pose = POSES[order[(t // EPISODE_NS) % len(POSES)]]
                self.memory = dict(zip(RIGHT_ARM, pose))
                self.episodes.append([])
            if t % TICK_NS == 0 and not queue:
                for event in self.engine.tick(t):
                    self.emit(event)
                    if isinstance(event, MacroActionCreated):
                        self.macros.append(event)
                        queue.extend((event.action_id, call) for call in event.calls)
            if queue:
                action_id, call = queue.popleft()
                motor = call.params["motor"]
                if call.function == "function_0007":
                    lo, hi = RANGES[motor]
                    self.memory[motor] = min(max(self.memory[motor] + call.params["delta"], lo), hi)
                self.emit(PerceptionRecorded(t_ns=t, perception_id=ids.next(), name=motor,
                                             value=self.memory[motor], action_id=action_id))
        self.episodes = [e for e in self.episodes if len(e) == 20]
        return self

    def time_on_task(self, episodes: slice) -> float:
        chosen = self.episodes[episodes]
        return float(np.mean([np.mean(e) for e in chosen]))
