"""Which Neo4j to talk to, as given by the environment (``NEO4J_URI`` and friends).

Nothing here opens a connection: :mod:`mhbp.graphdb.connect` turns settings into a driver, and
:mod:`mhbp.graphdb.server` makes the settings of the local server.
"""

from __future__ import annotations

import os
from dataclasses import dataclass


@dataclass(frozen=True)
class Neo4jSettings:
    uri: str
    username: str
    password: str
    database: str = "neo4j"

    def __repr__(self) -> str:  # never show the password
        return f"Neo4jSettings(uri={self.uri!r}, username={self.username!r}, database={self.database!r})"


def settings_from_env() -> Neo4jSettings | None:
    """Settings from ``NEO4J_*`` variables, or None when ``NEO4J_URI`` is not set."""
    uri = os.environ.get("NEO4J_URI")
    if not uri:
        return None
    return Neo4jSettings(
        uri=uri,
        username=os.environ.get("NEO4J_USERNAME", "neo4j"),
        password=os.environ.get("NEO4J_PASSWORD", ""),
        database=os.environ.get("NEO4J_DATABASE", "neo4j"),
    )
