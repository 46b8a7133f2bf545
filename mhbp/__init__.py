"""mHBP: my Human Brain Project — an agent that learns its own body by babbling, brainstorming
and deciding from an episode graph."""

__version__ = "0.1.0"
