"""The ``neo4j`` / ``mujoco`` markers (``tests/markers.py``): every collected test that asks for a
Neo4j fixture carries ``neo4j`` (checked over all the tests this session collected, deselected ones
included), and the MuJoCo rule reads the import graph right. A test that gets a Neo4j fixture only
at run time is caught by the teardown check in ``tests/conftest.py``."""

from __future__ import annotations

import pytest

from tests import markers


def test_every_test_that_asks_for_neo4j_carries_the_marker(request: pytest.FixtureRequest) -> None:
    assert request.node in markers.COLLECTED
    uses = [item for item in markers.COLLECTED if markers.NEO4J_FIXTURE in item.fixturenames]
    unmarked = [item.nodeid for item in uses if item.get_closest_marker("neo4j") is None]
    assert unmarked == [], unmarked
    assert request.node.get_closest_marker("neo4j") is None, "this test uses no Neo4j fixture"


@pytest.mark.parametrize(
    ("module", "loads"),
    [
        ("mhbp.body", True),
        ("mhbp.body.perception", True),
        ("mhbp.run.record", True),  # through a function-level import
        ("tests.body.test_body_model", True),
        ("recorders.reader", False),
        ("projections.project", False),
        ("mhbp.cli.app", False),  # a command's code loads when it runs
        ("tests.run.test_tutor_protocol", False),
    ],
)
def test_the_mujoco_rule_follows_the_import_graph(module: str, loads: bool) -> None:
    assert markers.reaches_mujoco(module) is loads


def test_every_test_has_a_timeout(request: pytest.FixtureRequest) -> None:
    """pytest-timeout is active with the project's default; a module can ask for more."""
    assert request.config.pluginmanager.hasplugin("timeout")
    assert float(request.config.getini("timeout")) == 120
    longer = [item for item in markers.COLLECTED if (mark := item.get_closest_marker("timeout")) and mark.args[0] > 120]
    assert all(item.get_closest_marker("slow") or item.get_closest_marker("neo4j") for item in longer)
