"""The ``inproc`` backend: the in-process episode memory (``projections.episode_memory``) as the engines' memory."""

from __future__ import annotations

from mhbp.engines.memory.base import DecisionInputs, DecisionRequest
from mhbp.engines.memory.gather import gather
from projections.episode_memory import EpisodeMemoryProjector


class InProcessMemory(EpisodeMemoryProjector):
    """Fed every event as it is emitted, so it is always in sync; needs no database."""

    def sync(self) -> None:
        """Nothing to wait for: each event was applied when the agent emitted it."""

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        return gather(self, request)
