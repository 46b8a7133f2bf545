"""The ``inproc`` backend: the in-process episode memory (``projections.memory``) as the engines' memory."""

from __future__ import annotations

from mhbp.engines.memory.base import DecisionInputs, DecisionRequest
from mhbp.engines.memory.gather import gather
from projections.memory import MemoryProjector


class InProcessMemory(MemoryProjector):
    """Fed every event as it is emitted, so it is always in sync; needs no database."""

    def sync(self) -> None:
        """Nothing to wait for: each event was applied when the agent emitted it."""

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        return gather(self, request)
