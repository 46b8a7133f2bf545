"""Hand-built episodes for the Decision Engine tests: events in, a real Neo4j graph out.

The events go through the real ``projections.graph.GraphProjector``, so the engine reads exactly
the graph a recording builds. Times are given in simulated seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import neo4j

from mhbp.config.model import RunConfig
from mhbp.engines import base
from mhbp.engines.decision import DecisionEngine
from mhbp.graphdb.read import GraphReader
from mhbp.ids import IdCounter
from tests.factories.queries import TEST_QUERIES
from recorders.events import (
    Event,
    FeedbackGiven,
    MacroActionCreated,
    MicroCall,
    PerceptionRecorded,
    RunStarted,
    StateCreated,
)


def ns(seconds: float) -> int:
    return round(seconds * 1e9)


@dataclass
class Episode:
    """Builds one run's events in time order with one shared id counter."""

    ids: IdCounter = field(default_factory=IdCounter)
    events: list[Event] = field(default_factory=list)
    state_perceptions: int = 100

    def perceive(self, t: float, name: str, value: float, action: int | None = None) -> int:
        pid = self.ids.next()
        self.events.append(PerceptionRecorded(t_ns=ns(t), perception_id=pid, name=name, value=value, action_id=action))
        return pid

    def action(self, t: float, joint: str = "RArmEly", position: float = 0.5) -> int:
        aid = self.ids.next()
        call = MicroCall("function_0002", {"name": joint, "position": position, "multiplier": 1.0})
        self.events.append(MacroActionCreated(t_ns=ns(t), action_id=aid, engine="babbling", calls=(call,)))
        return aid

    def state(self, t: float, action_ids: tuple[int, ...] = ()) -> int:
        """A State as the engine would make it: the newest readings at ``t``."""
        readings = sorted(
            (e for e in self.events if isinstance(e, PerceptionRecorded) and e.t_ns <= ns(t)),
            key=lambda e: (e.t_ns, e.perception_id), reverse=True,
        )[: self.state_perceptions]
        values: dict[str, float] = {}
        for e in readings:
            values.setdefault(e.name, e.value)
        sid = self.ids.next()
        self.events.append(StateCreated(
            t_ns=ns(t), state_id=sid, perception_ids=tuple(e.perception_id for e in readings),
            values=dict(sorted(values.items())), action_ids=action_ids,
        ))
        return sid

    def reward(self, t: float, value: float, action: int | None = None, source: str = "tutor") -> int:
        rid = self.ids.next()
        self.events.append(FeedbackGiven(t_ns=ns(t), reward_id=rid, value=value, source=source, action_id=action))
        return rid


def stream(run_id: str, config: RunConfig, episode: Episode) -> list[Event]:
    """The episode as a log would hold it: a header, then the events in time order."""
    header = RunStarted(
        t_ns=0, run_id=run_id, experiment="test", seed=0, config=config.to_dict(),
        body_name="none", body_sha256="0" * 64, versions={},
    )
    return [header, *sorted(episode.events, key=lambda e: e.t_ns)]


def write(driver: neo4j.Driver, database: str, run_id: str, config: RunConfig, episode: Episode) -> None:
    """Project the episode's events into the graph with the real projector (header first)."""
    from projections.graph import GraphProjector

    projector = GraphProjector(driver, database)
    for index, event in enumerate(stream(run_id, config, episode)):
        projector.process_event(index, event)
    projector.flush()


def delete(driver: neo4j.Driver, database: str, run_id: str) -> None:
    with driver.session(database=database) as session:
        session.run(TEST_QUERIES.load("decision_fixture_delete"), {"run": run_id}).consume()


def engine(driver: neo4j.Driver, database: str, run_id: str, config: RunConfig, episode: Episode,
           memory: str | None = None, written: RunConfig | None = None) -> DecisionEngine:
    """A Decision Engine over the run, numbering new nodes after the episode's last id.

    ``memory`` (default the config's ``decision.memory``): ``neo4j`` reads the graph :func:`write`
    built; ``inproc`` is fed the same events (header first, in time order), with the header of
    ``written`` (the config the graph was written with; default ``config``)."""
    import numpy as np

    from mhbp.engines.memory import open_memory

    kind = memory or config.decision.memory
    reader = GraphReader(driver, database, run_id)
    mem = open_memory(kind, window=config.decision.state_perceptions, graph=reader, sync=lambda: None)
    for index, event in enumerate(stream(run_id, written or config, episode)):
        mem.process_event(index, event)
    ctx = base.EngineContext(
        config=config, rng=np.random.default_rng(0),
        body=None,  # type: ignore[arg-type]  # the Decision Engine never reads the body
        ids=IdCounter(episode.ids.peek), memory=mem,
    )
    return DecisionEngine(ctx)


def ensure_schema(driver: neo4j.Driver, database: str) -> None:
    """The projector's constraints and indexes (the Decision Engine's (run, name, value) index among them)."""
    from projections.graph import ensure_schema as projector_schema

    projector_schema(driver, database)
