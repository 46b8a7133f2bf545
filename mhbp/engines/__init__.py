"""The engines: Babbling, Brainstorm, Understanding, Decision (and any registered Engine X)."""
