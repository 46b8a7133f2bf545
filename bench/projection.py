"""Benchmark: the batched graph projector against the thesis's way of writing (one query and one
transaction per node and per relationship, as py2neo's ``graph.create`` was used), side by side in
one run on the same seeded synthetic log; then the batched projector's peak memory at 10k and 100k
events, each in a fresh subprocess.

    NEO4J_URI=bolt://127.0.0.1:7687 NEO4J_USERNAME=neo4j NEO4J_PASSWORD=… \\
        .venv/bin/python bench/projection.py [--sizes 10000 100000] [--per-event-prefix 5000]

Events/s counts every log event (also the kinds the graph ignores), so the two sides are
comparable; the per-event side is measured on the first ``--per-event-prefix`` events of each log
and its rate reported. Every run it creates is dropped again.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
import tracemalloc
from itertools import islice
from typing import Any

import neo4j

from mhbp import cypher
from mhbp.paths import REPO_ROOT
from mhbp.graphdb.connect import open_driver, resolve_settings
from projections.rows import action_row, perception_row, reward_row, state_row
from tests.factories import synthetic as _synthetic
from projections.chain import plan_chain
from projections.fingerprint import graph_drop, graph_stats
from projections.graph import GraphProjector
from recorders.events import FeedbackGiven, MacroActionCreated, PerceptionRecorded, RunStarted, StateCreated

GRAPH = {"sequence_rel": "SEQUENCE", "created_rel": True, "generic_sequence": True}
SEED = 7


class PerEventWriter:
    """The thesis's way: every node and every relationship is its own query in its own transaction."""

    def __init__(self, driver: neo4j.Driver, database: str) -> None:
        self.driver, self.database = driver, database
        self.run = ""
        self.chain: tuple[int, int] | None = None
        self.generic: tuple[int, int] | None = None
        self.transactions = 0

    def _tx(self, name: str, **params: Any) -> None:
        self.driver.execute_query(cypher.load(name), {"run": self.run, **params}, database_=self.database)
        self.transactions += 1

    def process_event(self, index: int, e: Any) -> None:
        if isinstance(e, RunStarted):
            self.run = e.run_id
            from projections.base import canonical_json, parameters

            self._tx("project_run", experiment=e.experiment, seed=e.seed, body_name=e.body_name,
                     body_sha256=e.body_sha256, config=canonical_json(e.config), parameters=parameters(e.config))
        elif isinstance(e, MacroActionCreated):
            row = action_row(e)
            self._tx("project_actions", rows=[row])
            self._link_generic(row)
        elif isinstance(e, PerceptionRecorded):
            row = perception_row(e)
            self._tx("project_perceptions", rows=[row])
            if row["action_id"] is not None:
                self._tx("project_created_from_perceptions", ids=[row["id"]])
        elif isinstance(e, (StateCreated, FeedbackGiven)):
            row = state_row(e) if isinstance(e, StateCreated) else reward_row(e)
            self._tx("project_states" if isinstance(e, StateCreated) else "project_rewards", rows=[row])
            plan = plan_chain(self.chain, [(row["t_ns"], row["id"])])
            for pair in plan.pairs:
                self._tx("project_chain_sequence", pairs=[pair])
            self.chain = plan.tail
            self._link_generic(row)

    def _link_generic(self, row: dict[str, Any]) -> None:
        plan = plan_chain(self.generic, [(row["t_ns"], row["id"])])
        for pair in plan.pairs:
            self._tx("project_generic", pairs=[pair])
        self.generic = plan.tail

    def flush(self) -> None:
        """Nothing is buffered."""


def _run(projector: Any, events: Any) -> tuple[int, float]:
    start = time.perf_counter()
    n = 0
    for index, event in enumerate(events):
        projector.process_event(index, event)
        n += 1
    projector.flush()
    return n, time.perf_counter() - start


def compare(driver: neo4j.Driver, database: str, sizes: list[int], prefix: int, batch_size: int) -> list[dict[str, Any]]:
    results = []
    for size in sizes:
        run = f"bench-proj-{os.getpid()}-{size}"
        graph_drop(driver, database, run)
        log = list(_synthetic.events(run, size, seed=SEED, **GRAPH))  # generated before timing
        batched = GraphProjector(driver, database, batch_size=batch_size)
        n, seconds = _run(batched, log)
        labels, types = graph_stats(driver, database, run)
        writes = sum(v for k, v in labels.items() if k != "Projection") + sum(types.values())
        graph_drop(driver, database, run)
        slow = PerEventWriter(driver, database)
        m, slow_seconds = _run(slow, islice(log, prefix))
        del log
        graph_drop(driver, database, run)
        results.append({
            "events": size, "graph_writes": writes, "batched_s": seconds, "batched_eps": n / seconds,
            "batched_tx": batched.transactions, "per_event_events": m, "per_event_s": slow_seconds,
            "per_event_eps": m / slow_seconds, "per_event_tx": slow.transactions,
        })
    return results


def memory_child(size: int, batch_size: int) -> None:
    """Project ``size`` events in this (fresh) process; print peak RSS before and after as JSON."""
    settings = resolve_settings(start_local=False)
    driver = open_driver(settings)
    run = f"bench-mem-{os.getpid()}-{size}"
    projector = GraphProjector(driver, settings.database, batch_size=batch_size)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    n, seconds = _run(projector, _synthetic.events(run, size, seed=SEED, **GRAPH))
    traced = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    graph_drop(driver, settings.database, run)
    driver.close()
    print(json.dumps({"events": n, "rss_before_mb": before / 1024, "rss_peak_mb": after / 1024,
                      "traced_peak_mb": traced / 2**20, "seconds": seconds}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000])
    ap.add_argument("--per-event-prefix", type=int, default=5_000)
    ap.add_argument("--batch-size", type=int, default=2000)
    ap.add_argument("--memory-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.memory_child:
        memory_child(args.memory_child, args.batch_size)
        return
    settings = resolve_settings(start_local=False)
    driver = open_driver(settings)
    load = os.getloadavg()
    try:
        rows = compare(driver, settings.database, args.sizes, args.per_event_prefix, args.batch_size)
    finally:
        driver.close()
    print(f"graph options {GRAPH}, seed {SEED}, batch size {args.batch_size}, "
          f"load average before/after {load[0]:.1f}/{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print("| log events | graph writes | batched: events/s (tx) | per-event: events/s (tx, events measured) | ratio |")
    print("|---:|---:|---:|---:|---:|")
    for r in rows:
        print(f"| {r['events']:,} | {r['graph_writes']:,} | {r['batched_eps']:,.0f} ({r['batched_tx']}) "
              f"| {r['per_event_eps']:,.0f} ({r['per_event_tx']:,}, first {r['per_event_events']:,}) "
              f"| {r['batched_eps'] / r['per_event_eps']:,.1f}× |")
    print()
    print("| log events | Python heap peak while projecting (tracemalloc, MB) | RSS after imports (MB) | peak RSS (MB) |")
    print("|---:|---:|---:|---:|")
    for size in args.sizes:
        # as a module from the repository root, like the parent: it imports tests.factories
        out = subprocess.run([sys.executable, "-m", "bench.projection", "--memory-child", str(size),
                              "--batch-size", str(args.batch_size)],
                             capture_output=True, text=True, check=True, cwd=REPO_ROOT)
        m = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"| {m['events']:,} | {m['traced_peak_mb']:.1f} | {m['rss_before_mb']:.1f} | {m['rss_peak_mb']:.1f} |")


if __name__ == "__main__":
    main()
