"""How mHBP reaches Neo4j: the settings to use (the environment's, else the local server's) and a
connected driver.

``NEO4J_URI`` / ``NEO4J_USERNAME`` / ``NEO4J_PASSWORD`` / ``NEO4J_DATABASE`` select any Neo4j 5
server (``neo4j+s://`` for Aura or a cluster); see :mod:`mhbp.graphdb.settings`. Without
``NEO4J_URI`` the local server managed by ``mhbp db`` is used (see :mod:`mhbp.graphdb.server`).

A server that goes away is reported, not waited for: a connection attempt gives up after
``CONNECT_TIMEOUT_S``, a managed transaction (which retries transient errors and deadlocks
quietly) after ``RETRY_TIME_S`` of retrying, and taking a connection from the pool after
``ACQUIRE_TIMEOUT_S``; so a recording whose server dies ends with one line within about 15 s of
its next graph write (the retries back off exponentially, so the last wait may pass
``RETRY_TIME_S``; the live graph is written a batch of events at a time, see
``projections.graph.DEFAULT_BATCH_SIZE``, and before every read with ``--memory neo4j``). The driver's
own log lines (retry warnings spread over several lines) are silenced; what fails for good is
raised and reported in one line.
"""

from __future__ import annotations

import logging

import neo4j

from mhbp.cypher import load
from mhbp.errors import ConfigError, Neo4jUnavailableError
from mhbp.graphdb import server as neo4j_server
from mhbp.graphdb.settings import Neo4jSettings, settings_from_env

CONNECT_TIMEOUT_S = 5.0
"""Longest wait for one TCP/Bolt connection (the driver's ``connection_timeout``)."""
RETRY_TIME_S = 5.0
"""Longest time a managed transaction retries transient failures (``max_transaction_retry_time``)."""
ACQUIRE_TIMEOUT_S = 20.0
"""Longest wait for a connection from the pool (``connection_acquisition_timeout``)."""


def quiet_driver_logs() -> None:
    """Keep the driver's log records (retry warnings, defunct-connection errors) off stderr.

    A handler on the ``neo4j`` logger stops Python's last-resort printing; an application that
    configures logging still receives them through the root logger."""
    logger = logging.getLogger("neo4j")
    if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
        logger.addHandler(logging.NullHandler())


BOLT_SCHEMES = ("bolt", "bolt+s", "bolt+ssc", "neo4j", "neo4j+s", "neo4j+ssc")


def resolve_settings(start_local: bool = True) -> Neo4jSettings:
    """Environment settings if given, else the local server's (started when ``start_local``)."""
    env = settings_from_env()
    if env is not None:
        return env
    return neo4j_server.local_settings(start=start_local)


def open_driver(settings: Neo4jSettings) -> neo4j.Driver:
    """A connected driver; a bad URI, an unreachable server, wrong credentials or a missing database
    is a clear error."""
    scheme = settings.uri.split("://", 1)[0] if "://" in settings.uri else ""
    if scheme not in BOLT_SCHEMES:
        raise ConfigError(
            f"NEO4J_URI {settings.uri!r} is not a Bolt address (scheme must be one of {', '.join(BOLT_SCHEMES)})",
            hint="e.g. NEO4J_URI=bolt://127.0.0.1:7687, or neo4j+s://… for Aura",
        )
    try:
        quiet_driver_logs()
        driver = neo4j.GraphDatabase.driver(
            settings.uri, auth=(settings.username, settings.password), connection_timeout=CONNECT_TIMEOUT_S,
            max_transaction_retry_time=RETRY_TIME_S, connection_acquisition_timeout=ACQUIRE_TIMEOUT_S,
        )
    except (neo4j.exceptions.ConfigurationError, ValueError) as exc:
        raise ConfigError(f"NEO4J_URI {settings.uri!r} is not usable: {' '.join(str(exc).split())}") from None
    try:
        driver.verify_connectivity()
        driver.execute_query(load("db_ping"), database_=settings.database)
    except neo4j.exceptions.AuthError:
        driver.close()
        raise Neo4jUnavailableError(
            f"Neo4j at {settings.uri} refused the credentials of user '{settings.username}'",
            hint="check NEO4J_USERNAME / NEO4J_PASSWORD, or unset NEO4J_URI to use the local server",
        ) from None
    except neo4j.exceptions.ClientError as exc:  # after AuthError, which is a ClientError
        driver.close()
        if exc.code != "Neo.ClientError.Database.DatabaseNotFound":
            raise
        raise Neo4jUnavailableError(
            f"Neo4j at {settings.uri} has no database {settings.database!r}",
            hint="set NEO4J_DATABASE to an existing database, or unset it for 'neo4j'",
        ) from None
    except (neo4j.exceptions.ServiceUnavailable, neo4j.exceptions.DriverError, OSError, ValueError) as exc:
        driver.close()
        raise Neo4jUnavailableError(
            f"no Neo4j answers at {settings.uri}: {' '.join(str(exc).split())}",  # the driver's text spans lines
            hint="start the local server with 'mhbp db start' or point NEO4J_URI at a running one",
        ) from None
    return driver


def driver_or_open(driver: neo4j.Driver | None, database: str | None) -> tuple[neo4j.Driver, str, bool]:
    """``(driver, database, opened)``: the caller's driver, or one opened from
    :func:`resolve_settings` (``opened`` is then True and the caller closes it)."""
    if driver is not None:
        return driver, database or "neo4j", False
    settings = resolve_settings()
    return open_driver(settings), database or settings.database, True
