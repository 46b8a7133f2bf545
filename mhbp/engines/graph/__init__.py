"""The ``graph`` engine: merged states, values backed up over the episode graph (see :mod:`.engine`)."""

from mhbp.engines.graph.config import GraphConfig
from mhbp.engines.graph.engine import GraphEngine

__all__ = ["GraphConfig", "GraphEngine"]
