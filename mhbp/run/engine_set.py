"""The engines of one run, built from its config: each with its own random stream and the run's graph reader.

The four built-in engines (babbling, brainstorm, understanding, decision — the last only when
``decision.enabled``) and the extra engines of ``engines.extra``, in that order. An extra engine
must have ``tick(now_ns) -> list[Event]``, so the loop can run it on its timer.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext, create_engine
from mhbp.engines.understanding import UnderstandingEngine
from mhbp.errors import ConfigError
from mhbp.graphdb.read import GraphReader
from mhbp.ids import IdCounter
from mhbp.seeding import named_stream

if TYPE_CHECKING:
    from mhbp.body.controller import Controller


@dataclass
class EngineSet:
    babbling: Any
    brainstorm: Any
    understanding: UnderstandingEngine
    decision: Any | None
    """None when ``decision.enabled`` is false."""
    extra: list[tuple[str, Any]] = field(default_factory=list)
    """``(name in engines.extra, engine)`` in config order."""


def build_engines(config: RunConfig, seed: int, graph: GraphReader, controller: Controller, ids: IdCounter) -> EngineSet:
    """Build every engine of a run; a config or body an engine refuses raises here."""

    def ctx(name: str) -> EngineContext:
        return EngineContext(config=config, rng=named_stream(seed, name), graph=graph, body=controller, ids=ids)

    babbling = create_engine("babbling", ctx("babbling"))
    brainstorm = create_engine("brainstorm", ctx("brainstorm"))
    understanding = UnderstandingEngine(ctx("understanding"), tutor_rng=named_stream(seed, "tutor"))
    decision = create_engine("decision", ctx("decision")) if config.decision.enabled else None
    extra = [(name, _timed_engine(name, ctx(name))) for name in config.engines.extra]
    return EngineSet(babbling, brainstorm, understanding, decision, extra)


def _timed_engine(name: str, ctx: EngineContext) -> Any:
    """Build extra engine ``name``; it must have ``tick(now_ns) -> list[Event]`` to run on a timer."""
    engine = create_engine(name, ctx)
    if not callable(getattr(engine, "tick", None)):
        raise ConfigError(
            f"engines.extra: engine '{name}' has no tick(now_ns) method, so the loop cannot run it on a timer",
            hint="give the engine class a tick(now_ns) -> list[Event] method, or remove it from engines.extra",
        )
    return engine
