"""What a bulk import leaves to Cypher, once the server runs on the imported store.

The importer writes the node and relationship files of :mod:`projections.bulk_files`; this adds the
rest so the database equals what ``GraphProjector`` builds from each log alone: the schema of
``schema_graph.cypher`` (and the run leases'), each run's Run and Parameter nodes and its
``(:Projection {name: 'graph'})`` position (``bulk_runs``: the projector's values, through the same
driver types), the empty lists the importer leaves out (``bulk_empty_lists``), the indexes waited
for, and a check that the database holds exactly the nodes and relationships written.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import neo4j

from mhbp import cypher
from mhbp.errors import GraphError
from projections.bulk import RunGraph
from projections.bulk_files import ImportFiles
from projections.graph import schema_statements
from projections.guard import guarded

RUNS_PER_STATEMENT = 500
INDEX_WAIT_S = 600


def finish_graph(driver: neo4j.Driver, database: str, runs: Sequence[RunGraph], files: ImportFiles) -> None:
    """Schema, run headers and positions, empty lists, indexes online, counts checked (see the module docstring)."""
    for text in [*schema_statements(), cypher.load("lease_schema")]:
        guarded(lambda t=text: driver.execute_query(t, database_=database), "creating the graph schema")
    rows = [{"run": r.run_id, **r.header, **r.position()} for r in runs]
    for start in range(0, len(rows), RUNS_PER_STATEMENT):
        chunk = rows[start:start + RUNS_PER_STATEMENT]
        guarded(lambda c=chunk: driver.execute_query(cypher.load("bulk_runs"), {"runs": c}, database_=database),
                "writing the runs' headers and positions")
    with driver.session(database=database) as session:  # IN TRANSACTIONS needs an auto-commit transaction
        guarded(lambda: session.run(cypher.load("bulk_empty_lists")).consume(), "writing the empty lists")
    guarded(lambda: driver.execute_query(cypher.load("bulk_await_indexes"), {"seconds": INDEX_WAIT_S}, database_=database),
            "waiting for the indexes")
    check_counts(driver, database, expected_counts(runs, files))


def expected_counts(runs: Sequence[RunGraph], files: ImportFiles) -> dict[str, int]:
    """What the database must hold: per label, per relationship type and in all."""
    want: dict[str, int] = {"Run": len(runs), "Parameter": sum(len(r.header["parameters"]) for r in runs),
                            "Projection": len(runs), **files.node_count, **files.relationship_count}
    want["all nodes"] = sum(v for k, v in want.items() if k in ("Run", "Parameter", "Projection", *files.node_count))
    want["all relationships"] = sum(files.relationship_count.values())
    return want


def check_counts(driver: neo4j.Driver, database: str, want: dict[str, int]) -> None:
    """Raise :class:`GraphError` naming the first count that differs from ``want``."""
    records, _, _ = guarded(lambda: driver.execute_query(cypher.load("bulk_counts"), database_=database),
                            "counting the imported graph")
    have: dict[str, Any] = {r["what"]: r["n"] for r in records}
    for what, n in want.items():
        if have.get(what) != n:
            raise GraphError(f"the imported database holds {have.get(what)} {what} where the logs make {n}")
