"""What a bulk import leaves to Cypher, once the server runs on the imported store.

The importer writes the node and relationship files of :mod:`projections.bulk_files` (and reports
how many it wrote, checked before the swap); this adds the rest so the database equals what
``GraphProjector`` builds from each log alone: each run's Run and Parameter nodes and its
``(:Projection {name: 'graph'})`` position (``bulk_runs``: the projector's values, through the same
driver types), the empty lists the importer leaves out (``bulk_empty_lists``), the schema of
``schema_graph.cypher`` (and the run leases'), and the indexes waited for. After a restart every
statement is compiled cold, so there are few of them.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import neo4j

from mhbp import cypher
from projections.bulk import RunGraph
from projections.graph import schema_statements
from projections.guard import guarded

RUNS_PER_STATEMENT = 500
INDEX_WAIT_S = 600


def finish_graph(driver: neo4j.Driver, database: str, runs: Sequence[RunGraph]) -> dict[str, float]:
    """Run headers and positions, empty lists, then the schema and the indexes online (see the
    module docstring); returns the wall seconds of each step. The data comes first, so each index
    is populated once, from the finished nodes, and all of them in one transaction."""
    marks = [time.monotonic()]
    rows = [{"run": r.run_id, **r.header, **r.position()} for r in runs]
    for start in range(0, len(rows), RUNS_PER_STATEMENT):
        chunk = rows[start:start + RUNS_PER_STATEMENT]
        guarded(lambda c=chunk: driver.execute_query(cypher.load("bulk_runs"), {"runs": c}, database_=database),
                "writing the runs' headers and positions")
    marks.append(time.monotonic())
    with driver.session(database=database) as session:  # IN TRANSACTIONS needs an auto-commit transaction
        guarded(lambda: session.run(cypher.load("bulk_empty_lists")).consume(), "writing the empty lists")
    marks.append(time.monotonic())

    def schema(tx: neo4j.ManagedTransaction) -> None:
        for text in [*schema_statements(), cypher.load("lease_schema")]:
            tx.run(text).consume()

    with driver.session(database=database) as session:
        guarded(lambda: session.execute_write(schema), "creating the graph schema")
    marks.append(time.monotonic())
    guarded(lambda: driver.execute_query(cypher.load("bulk_await_indexes"), {"seconds": INDEX_WAIT_S}, database_=database),
            "waiting for the indexes")
    marks.append(time.monotonic())
    return {step: marks[i + 1] - marks[i] for i, step in enumerate(("runs", "lists", "schema", "indexes"))}
