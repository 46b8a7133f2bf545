"""A canonical hash of one run's graph, and the run's node/relationship counts and deletion.

The fingerprint covers every node of the run except the ``:Projection`` bookkeeping node — its
sorted labels and all properties — and every relationship leaving those nodes — its type,
properties and the keys ``(labels, id)`` of both ends. Each item is written as canonical JSON
(sorted keys, floats via ``repr``), the lines are sorted and hashed with SHA-256, so Neo4j's
internal ids and the write order do not matter. The run id itself is left out (the ``run``
property and the Run node's ``id``), so two recordings of the same experiment and seed that got
different run ids can be compared.
"""

from __future__ import annotations

import hashlib
from typing import Any

import neo4j

from mhbp import cypher
from projections.base import canonical_json
from projections.guard import guarded

_RUN = "<run>"


def _read(driver: neo4j.Driver, database: str, name: str, run_id: str) -> list[neo4j.Record]:
    records, _, _ = guarded(
        lambda: driver.execute_query(
            cypher.load(name), {"run": run_id}, database_=database, routing_=neo4j.RoutingControl.READ
        ),
        f"reading run {run_id!r} ({name})",
    )
    return records


def _node_key(labels: list[str], node_id: Any) -> list[Any]:
    labels = sorted(labels)
    return [labels, _RUN if labels == ["Run"] else node_id]


def graph_fingerprint(driver: neo4j.Driver, database: str, run_id: str) -> str:
    """SHA-256 (hex) over the run's nodes and relationships; see the module docstring."""
    lines = []
    for rec in _read(driver, database, "graph_fingerprint_nodes", run_id):
        props = dict(rec["props"])
        props.pop("run", None)
        key = _node_key(rec["labels"], props.pop("id", None))
        lines.append("N" + canonical_json([key, props]))
    for rec in _read(driver, database, "graph_fingerprint_rels", run_id):
        end = _node_key(rec["b_labels"], rec["b_id"])
        if rec["b_run"] != run_id:
            end.append(rec["b_run"])  # a relationship into another run would be a bug: make it visible
        lines.append("R" + canonical_json([rec["type"], _node_key(rec["a_labels"], rec["a_id"]), end, dict(rec["props"])]))
    lines.sort()
    digest = hashlib.sha256()
    for line in lines:
        digest.update(line.encode())
        digest.update(b"\n")
    return digest.hexdigest()


def graph_stats(driver: neo4j.Driver, database: str, run_id: str) -> tuple[dict[str, int], dict[str, int]]:
    """``(nodes per label, relationships per type)`` of one run; empty dicts if it is not there."""
    labels = {r["label"]: r["n"] for r in _read(driver, database, "graph_stats_nodes", run_id)}
    types = {r["type"]: r["n"] for r in _read(driver, database, "graph_stats_rels", run_id)}
    return labels, types


def graph_drop(driver: neo4j.Driver, database: str, run_id: str) -> int:
    """Delete one run's nodes and relationships in bounded transactions; returns nodes deleted."""
    def run() -> int:
        with driver.session(database=database) as session:
            summary = session.run(cypher.load("graph_drop"), {"run": run_id}).consume()
            return summary.counters.nodes_deleted

    return guarded(run, f"dropping run {run_id!r}")
