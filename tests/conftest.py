"""Shared fixtures. Integration tests talk to a real Neo4j: the server named by ``NEO4J_URI``
or the local one managed by ``mhbp db`` (started by the README's test command)."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator

import pytest

os.environ.setdefault("_TYPER_FORCE_DISABLE_TERMINAL", "1")
os.environ.setdefault("COLUMNS", "120")


@pytest.fixture(scope="session")
def neo4j_settings():
    from mhbp.graphdb import resolve_settings

    return resolve_settings(start_local=True)


@pytest.fixture(scope="session")
def neo4j_driver(neo4j_settings) -> Iterator:
    from mhbp.graphdb import open_driver

    driver = open_driver(neo4j_settings)
    yield driver
    driver.close()


@pytest.fixture()
def run_id() -> str:
    """A fresh run id, so tests never see each other's nodes in the shared database."""
    return f"test-{uuid.uuid4().hex[:12]}"
