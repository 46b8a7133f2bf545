"""Read-only access to one run's graph through named queries (what engines may read)."""

from __future__ import annotations

import weakref
from typing import Any

import neo4j

from mhbp import cypher


class GraphReader:
    """Runs named read queries from ``mhbp/cypher/``, always scoped to one run (``$run``).

    The queries run as auto-commit reads in one session the reader keeps (opened at the first
    query, closed with :meth:`close` or when the reader is collected): a query is then one
    exchange with the server, where a managed transaction in a new session costs about three
    times the wall and server time (a ``RETURN 1`` on this machine at load 19: 1.3 ms against
    5.2 ms, server CPU 0.5 ms against 2.0 ms). A broken connection is reopened once.
    One thread at a time (as the engines run)."""

    def __init__(self, driver: neo4j.Driver, database: str, run_id: str) -> None:
        self._driver = driver
        self._database = database
        self.run_id = run_id
        self._session: neo4j.Session | None = None
        self._closer: weakref.finalize | None = None

    def query(self, name: str, **params: Any) -> list[neo4j.Record]:
        """Rows of the named query (records: ``row["column"]``); ``run`` is passed for you."""
        text = cypher.load(name)
        values = {"run": self.run_id, **params}
        try:
            return list(self._open().run(text, values))
        except (neo4j.exceptions.SessionExpired, neo4j.exceptions.ServiceUnavailable):
            self.close()  # a read changes nothing: ask again on a new connection
            return list(self._open().run(text, values))

    def _open(self) -> neo4j.Session:
        if self._session is None:
            self._session = self._driver.session(database=self._database, default_access_mode=neo4j.READ_ACCESS)
            self._closer = weakref.finalize(self, self._session.close)
        return self._session

    def close(self) -> None:
        """Close the reader's session (a later query opens another)."""
        if self._closer is not None:
            self._closer()
        self._session = self._closer = None
