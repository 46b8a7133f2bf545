"""Shared fixtures. Integration tests talk to a real Neo4j: the server named by ``NEO4J_URI``
or the local one managed by ``mhbp db`` (started by the README's test command)."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator

import pytest

from tests import markers

os.environ.setdefault("_TYPER_FORCE_DISABLE_TERMINAL", "1")
os.environ.setdefault("COLUMNS", "120")


@pytest.fixture(scope="session")
def neo4j_settings() -> Iterator:
    """``NEO4J_*`` settings, else the local server's; a local server started here is stopped at the end."""
    from mhbp.graphdb import server as neo4j_server
    from mhbp.graphdb.connect import resolve_settings
    from mhbp.graphdb.settings import settings_from_env

    started_here = settings_from_env() is None and not neo4j_server.server_status().running
    yield resolve_settings(start_local=True)
    if started_here:
        neo4j_server.stop_server()


@pytest.fixture(scope="session")
def neo4j_driver(neo4j_settings) -> Iterator:
    from mhbp.graphdb.connect import open_driver

    driver = open_driver(neo4j_settings)
    yield driver
    driver.close()


@pytest.fixture()
def run_id() -> str:
    """A fresh run id, so tests never see each other's nodes in the shared database."""
    return f"test-{uuid.uuid4().hex[:12]}"


@pytest.fixture(scope="session")
def neo4j_env(neo4j_settings) -> dict[str, str]:
    """``NEO4J_*`` variables that point a child ``mhbp`` process at the test server (a child with
    its own ``XDG_DATA_HOME`` cannot find the local server's state by itself)."""
    return {
        "NEO4J_URI": neo4j_settings.uri,
        "NEO4J_USERNAME": neo4j_settings.username,
        "NEO4J_PASSWORD": neo4j_settings.password,
        "NEO4J_DATABASE": neo4j_settings.database,
    }


@pytest.fixture()
def cleanup(neo4j_driver, neo4j_settings) -> Iterator[list[str]]:
    """Run ids to drop from the shared database after the test (append them as you record)."""
    from projections.fingerprint import graph_drop

    ids: list[str] = []
    yield ids
    for run in ids:
        graph_drop(neo4j_driver, neo4j_settings.database, run)


@pytest.hookimpl(tryfirst=True)  # before ``-m`` deselects by marker
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark each test ``neo4j`` / ``mujoco`` by what it uses (the rule is in ``tests/markers.py``)."""
    markers.COLLECTED[:] = items
    for item in items:
        used = getattr(item, "fixturenames", ())
        if markers.NEO4J_FIXTURE in used:
            item.add_marker(pytest.mark.neo4j)
        info = getattr(item, "_fixtureinfo", None)  # pytest's record of the fixtures the test resolved
        defs = info.name2fixturedefs.values() if info is not None else ()
        modules = {getattr(getattr(item, "module", None), "__name__", ""), *(d.func.__module__ for chain in defs for d in chain)}
        if any(m in markers.project_modules() and markers.reaches_mujoco(m) for m in modules):
            item.add_marker(pytest.mark.mujoco)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item: pytest.Item) -> Iterator[None]:
    """A test that got a Neo4j fixture at run time (``request.getfixturevalue``) must carry ``neo4j`` too."""
    got = set(getattr(getattr(item, "_request", None), "_fixture_defs", ()))  # pytest's record, getfixturevalue included
    yield  # the fixtures are torn down first, so a failure here leaves pytest's state consistent
    if markers.NEO4J_FIXTURE in got and item.get_closest_marker("neo4j") is None:
        pytest.fail(f"{item.nodeid} uses {markers.NEO4J_FIXTURE} without the neo4j marker: mark it (see tests/markers.py)",
                    pytrace=False)
