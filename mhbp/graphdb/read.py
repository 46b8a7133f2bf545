"""Read-only access to one run's graph through named queries (what engines may read)."""

from __future__ import annotations

from typing import Any

import neo4j

from mhbp import cypher


class GraphReader:
    """Runs named read queries from ``mhbp/cypher/``, always scoped to one run (``$run``)."""

    def __init__(self, driver: neo4j.Driver, database: str, run_id: str) -> None:
        self._driver = driver
        self._database = database
        self.run_id = run_id

    def query(self, name: str, **params: Any) -> list[dict[str, Any]]:
        """Rows of the named query as dicts; ``run`` is passed for you."""
        records, _, _ = self._driver.execute_query(
            cypher.load(name),
            {"run": self.run_id, **params},
            database_=self._database,
            routing_=neo4j.RoutingControl.READ,
        )
        return [record.data() for record in records]
