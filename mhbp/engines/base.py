"""What every engine gets, and the registry engines are found in by name.

An engine reads only what its :class:`EngineContext` gives it — the run config, its own random
stream, read-only graph queries, a read-only view of the body — and returns events. It never
writes the graph, the tables or the log itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from mhbp.config.model import RunConfig
from mhbp.graphdb.read import GraphReader
from mhbp.ids import IdCounter
from mhbp.registry import Registry
from recorders.events import Event

if TYPE_CHECKING:
    from mhbp.body.controller import Controller


@dataclass
class EngineContext:
    """Everything an engine may read."""

    config: RunConfig
    rng: np.random.Generator
    """The engine's own stream: a child of the run's SeedSequence, chosen by engine name."""
    graph: GraphReader
    body: Controller
    """Read-only use: motors, ranges, site positions. Engines never call ``execute``."""
    ids: IdCounter


class Engine(Protocol):
    """The smallest common shape: a registered name, built from a context."""

    name: str

    def __init__(self, ctx: EngineContext) -> None: ...


class TimedEngine(Protocol):
    """An extra engine (``engines.extra``): the loop calls ``tick`` every ``engines.interval_seconds``."""

    name: str

    def tick(self, now_ns: int) -> list[Event]:
        """Events to log now; a ``MacroActionCreated`` among them is queued for the controller."""
        ...


ENGINES: Registry[type] = Registry("engine")
"""Engine classes by name. Adding the thesis's "Engine X" is one module and one ``ENGINES.register``."""


def engine_rng(seed: int, name: str) -> np.random.Generator:
    """The own stream of engine ``name`` in run ``seed`` (a SeedSequence child keyed by CRC-32 of the name)."""
    from mhbp.seeding import named_stream

    return named_stream(seed, name)


def create_engine(name: str, ctx: EngineContext) -> Engine:
    """Build the registered engine ``name``; an unknown name gets "did you mean"."""
    _load_builtin_engines()
    cls = ENGINES.get(name)
    return cls(ctx)


def _load_builtin_engines() -> None:
    """Import the shipped engine modules so they register themselves (idempotent)."""
    import importlib

    for module in ("babbling", "brainstorm", "understanding", "decision", "curiosity"):
        importlib.import_module(f"mhbp.engines.{module}")
