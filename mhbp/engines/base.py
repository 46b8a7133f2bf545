"""What every engine gets (:class:`EngineContext`), and building an engine by name (:func:`create_engine`;
the names are found by :mod:`mhbp.registry`).

An engine reads only what its :class:`EngineContext` gives it — the run config, its own random
stream, the episode memory (``mhbp.engines.memory``: in-process or the live graph, the same
typed records either way), a read-only view of the body — and returns events. It never
writes the graph, the tables or the log itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from mhbp.config.model import RunConfig
from mhbp.engines.memory.base import EpisodeMemory
from mhbp.registry import ENGINES
from mhbp.ids import IdCounter
from recorders.events import Event

if TYPE_CHECKING:
    from mhbp.body.controller import Controller


@dataclass
class EngineContext:
    """Everything an engine may read."""

    config: RunConfig
    rng: np.random.Generator
    """The engine's own stream: a child of the run's SeedSequence, chosen by engine name."""
    body: Controller
    """Read-only use: motors, ranges, site positions. Engines never call ``execute``."""
    ids: IdCounter
    settings: Any = None
    """The engine's own settings (an instance of its ``Config`` dataclass, from ``[engines.<name>]``), or None."""
    memory: EpisodeMemory | None = None
    """The episode memory, synced before engines are asked (None for an engine that reads none)."""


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


def create_engine(name: str, ctx: EngineContext) -> Engine:
    """Build the engine ``name`` names (see :mod:`mhbp.registry`); an unknown name gets "did you mean"."""
    return ENGINES.get(name)(ctx)
