"""Named statements load from a folder: production ``mhbp/cypher/``, the tests' ``tests/cypher/``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from mhbp import cypher
from mhbp.cypher import Queries
from mhbp.errors import RegistryError
from tests.factories.queries import TEST_QUERIES


def test_each_folder_has_its_own_statements() -> None:
    assert "db_probe_write" in TEST_QUERIES.names() and "db_probe_write" not in cypher.names()
    assert "MERGE" in TEST_QUERIES.load("db_probe_write") or "CREATE" in TEST_QUERIES.load("db_probe_write")
    assert cypher.load("db_ping") == cypher.QUERIES.load("db_ping")
    with pytest.raises(RegistryError, match=r"unknown Cypher statement 'db_probe_write'.*files live in .*cypher"):
        cypher.load("db_probe_write")


def test_an_unknown_name_gets_did_you_mean(tmp_path: Path) -> None:
    (tmp_path / "count_nodes.cypher").write_text("MATCH (n {run: $run}) RETURN count(n) AS n\n")
    queries = Queries(tmp_path)
    assert queries.names() == ["count_nodes"]
    assert queries.load("count_nodes").startswith("MATCH")
    with pytest.raises(RegistryError, match="did you mean 'count_nodes'"):
        queries.load("count_node")


@pytest.mark.parametrize("queries", [cypher.QUERIES, TEST_QUERIES, Queries(Path(__file__).resolve().parents[1] / "bench" / "cypher")])
def test_statements_take_parameters_not_spliced_text(queries: Queries) -> None:
    """No statement holds a Python format field; values come in as ``$parameters``."""
    assert queries.names()
    for name in queries.names():
        text = queries.load(name)
        assert not re.search(r"\{[A-Za-z_][A-Za-z0-9_]*\}", text.replace("{run: $run}", "")), name
