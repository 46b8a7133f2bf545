"""The engines of one run, built from its config: each with its own random stream and the run's
episode memory (what the engines read).

The four built-in engines (babbling, brainstorm, understanding, decision — the last only when
``decision.enabled``) and the extra engines of ``engines.extra``, in that order, each found by
:mod:`mhbp.registry` and given its ``[engines.<name>]`` settings (``EngineContext.settings``).
An extra engine must have ``tick(now_ns) -> list[Event]``, so the loop can run it on its timer.
The stream of an extra engine is keyed by how ``engines.extra`` names it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext, create_engine
from mhbp.registry import ENGINES, config_class
from mhbp.engines.understanding import UnderstandingEngine
from mhbp.errors import ConfigError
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


def build_engines(config: RunConfig, seed: int, controller: Controller, ids: IdCounter,
                  memory: Any = None) -> EngineSet:
    """Build every engine of a run; a config or body an engine refuses raises here."""

    def ctx(name: str, settings: Any = None) -> EngineContext:
        return EngineContext(config=config, rng=named_stream(seed, name), body=controller, ids=ids,
                             settings=settings, memory=memory)

    babbling = create_engine("babbling", ctx("babbling"))
    brainstorm = create_engine("brainstorm", ctx("brainstorm"))
    understanding = UnderstandingEngine(ctx("understanding"), tutor_rng=named_stream(seed, "tutor"))
    decision = create_engine("decision", ctx("decision")) if config.decision.enabled else None
    extra = []
    for spec in config.engines.extra:
        cls = ENGINES.get(spec)
        extra.append((spec, _timed_engine(spec, cls, ctx(spec, _settings(config, cls)))))
    return EngineSet(babbling, brainstorm, understanding, decision, extra)


def _settings(config: RunConfig, cls: type) -> Any:
    """The engine's settings from ``[engines.<name>]`` (its ``Config`` defaults when the config has none)."""
    settings = config.engines.settings(cls.name)
    kind = config_class(cls)
    if settings is None and kind is not None:
        settings = kind()
    return settings


def _timed_engine(spec: str, cls: type, ctx: EngineContext) -> Any:
    """Build extra engine ``spec``; it must have ``tick(now_ns) -> list[Event]`` to run on a timer."""
    engine = cls(ctx)
    if not callable(getattr(engine, "tick", None)):
        raise ConfigError(
            f"engines.extra: engine '{spec}' has no tick(now_ns) method, so the loop cannot run it on a timer",
            hint="give the engine class a tick(now_ns) -> list[Event] method, or remove it from engines.extra",
        )
    return engine
