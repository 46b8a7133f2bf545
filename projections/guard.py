"""Neo4j driver failures as mHBP errors: what every graph read and write of a projection runs under."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import neo4j

from mhbp.errors import GraphError, Neo4jUnavailableError

T = TypeVar("T")


def guarded(fn: Callable[[], T], where: str, state: str = "") -> T:
    """Run ``fn``; a lost or unreachable server becomes :class:`Neo4jUnavailableError`, retries
    exhausted a :class:`GraphError` (``where`` says what was being done, ``state`` what is stored)."""
    try:
        return fn()
    except (neo4j.exceptions.ServiceUnavailable, neo4j.exceptions.SessionExpired, OSError) as exc:
        raise Neo4jUnavailableError(
            f"lost the Neo4j server while {where}: {exc}{state}",
            hint="start the server again (or fix NEO4J_URI) and run 'mhbp project LOG' again; it resumes",
        ) from None
    except neo4j.exceptions.AuthError as exc:
        raise Neo4jUnavailableError(f"Neo4j refused the credentials while {where}: {exc}") from None
    except neo4j.exceptions.TransientError as exc:
        raise GraphError(f"Neo4j kept failing transiently while {where} (retries exhausted): {exc}{state}") from None
