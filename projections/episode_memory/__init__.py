"""The in-process episode memory (the Decision Engine's read model): see :mod:`projections.episode_memory.episode`;
its answers are the typed records of :mod:`projections.episode_memory.records`."""

from projections.episode_memory.episode import EpisodeMemoryProjector
from projections.episode_memory.records import (
    Action,
    ChainNode,
    Key,
    NextState,
    Path,
    PlanNodes,
    Reading,
    Reward,
    SearchRange,
    SimilarReadings,
    State,
)
from projections.episode_memory.window import PerceptionWindow

__all__ = [
    "Action", "ChainNode", "EpisodeMemoryProjector", "Key", "NextState", "Path", "PlanNodes", "PerceptionWindow", "Reading",
    "Reward", "SearchRange", "SimilarReadings", "State",
]
