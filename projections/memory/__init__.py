"""The in-process episode memory (the Decision Engine's read model): see :mod:`projections.memory.episode`."""

from projections.memory.episode import MemoryProjector
from projections.memory.window import PerceptionWindow

__all__ = ["MemoryProjector", "PerceptionWindow"]
