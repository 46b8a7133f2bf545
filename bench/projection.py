"""Benchmark: the batched graph projector against the thesis's way of writing (one query and one
transaction per node and per relationship, as py2neo's ``graph.create`` was used), side by side in
one run on the same seeded synthetic log; then the batched projector's peak memory at 10k and 100k
events, each in a fresh subprocess.

    NEO4J_URI=bolt://127.0.0.1:7687 NEO4J_USERNAME=neo4j NEO4J_PASSWORD=… \\
        .venv/bin/python bench/projection.py [--sizes 10000 100000] [--per-event-prefix 5000] [--json]

Events/s counts every log event (also the kinds the graph ignores), so the two sides are
comparable; the per-event side is measured on the first ``--per-event-prefix`` events of each log
and its rate reported. Every run it creates is dropped again.

With ``--logs``, instead: the bulk rebuild (``mhbp project --rebuild``) beside ``mhbp project`` of
each log one after the other, over the same logs, on a private server of its own (a temporary home
on free ports, so nothing of yours is touched): events/s of each, the ratio, where the rebuild's
time went, and whether every run got the same fingerprint. Each ``--logs`` is one set (its own
fresh server); e.g. a sweep folder and the 3-hour experiment-11 log:

    .venv/bin/mhbp sweep experiment-11 --seeds 0-19 --sim-seconds 300 -o /tmp/sweep20 --workers 2
    nice -n 10 .venv/bin/mhbp record experiment-11 --sim-seconds 10800 --graph none -o /tmp/exp11-3h.mcap
    .venv/bin/python -m bench.projection --logs /tmp/sweep20 --logs /tmp/exp11-3h.mcap --json

``mhbp project``'s side is its work in one process (one driver, the log read and projected as the
command does), without the start of a Python process per log.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import tracemalloc
from itertools import islice
from pathlib import Path
from typing import Any

import neo4j

from mhbp import cypher
from mhbp import paths
from mhbp.paths import REPO_ROOT
from mhbp.graphdb import server as neo4j_server
from mhbp.graphdb.connect import open_driver, resolve_settings
from mhbp.graphdb.server import ServerConfig
from projections.rows import action_row, perception_row, reward_row, state_row
from tests.factories import synthetic as _synthetic
from projections.chain import plan_chain
from projections.bulk import log_paths
from projections.bulk_rebuild import rebuild
from projections.fingerprint import graph_drop, graph_fingerprint, graph_stats
from projections.graph import GraphProjector
from projections.project import project_log
from recorders.events import FeedbackGiven, MacroActionCreated, PerceptionRecorded, RunStarted, StateCreated
from recorders.reader import open_log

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


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _server_cpu(pid: int | None) -> float:
    """User + system CPU seconds the server process has used so far."""
    if pid is None:
        return 0.0
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _cpu(who: int) -> float:
    use = resource.getrusage(who)
    return use.ru_utime + use.ru_stime


def _fingerprints(cfg: ServerConfig, runs: list[str]) -> dict[str, str]:
    settings = neo4j_server.local_settings(start=False, cfg=cfg)
    driver = open_driver(settings)
    try:
        return {run: graph_fingerprint(driver, settings.database, run) for run in runs}
    finally:
        driver.close()


def rebuild_vs_project(logs: list[Path]) -> dict[str, Any]:
    """``mhbp project`` of each log, then one rebuild of them all, on a fresh private server."""
    found = log_paths(logs)
    runs = [open_log(p).header.run_id for p in found]
    events = sum(open_log(p).status().count for p in found)
    home = Path(tempfile.mkdtemp(prefix="mhbp-bench-rebuild-"))
    bolt = _free_port()
    http = _free_port()
    cfg = ServerConfig(home=home / "neo4j", cache=paths.cache_dir(), bolt_port=bolt, http_port=http)
    try:
        neo4j_server.start_server(cfg, progress=lambda _m: None)
        settings = neo4j_server.local_settings(start=False, cfg=cfg)
        driver = open_driver(settings)
        pid = neo4j_server.server_status(cfg).pid
        load = os.getloadavg()[0]
        cpu0, server0, began = _cpu(resource.RUSAGE_SELF), _server_cpu(pid), time.perf_counter()
        try:
            for log in found:
                project_log(log, {"graph": GraphProjector(driver, settings.database)})
        finally:
            driver.close()
        project_s = time.perf_counter() - began
        project_cpu = _cpu(resource.RUSAGE_SELF) - cpu0 + _server_cpu(pid) - server0
        projected = _fingerprints(cfg, runs)
        old_server = _server_cpu(pid)
        cpu0, children0, began = _cpu(resource.RUSAGE_SELF), _cpu(resource.RUSAGE_CHILDREN), time.perf_counter()
        result = rebuild(found, cfg)
        rebuild_s = time.perf_counter() - began
        new_pid = neo4j_server.server_status(cfg).pid
        rebuild_cpu = (_cpu(resource.RUSAGE_SELF) - cpu0 + _cpu(resource.RUSAGE_CHILDREN) - children0 - old_server
                       + _server_cpu(new_pid))
        rebuilt = _fingerprints(cfg, runs)
    finally:
        neo4j_server.stop_server(cfg)
        shutil.rmtree(home, ignore_errors=True)
    return {
        "logs": len(found), "runs": len(runs), "events": events, "nodes": result.nodes,
        "relationships": result.relationships, "load_before": load, "load_after": os.getloadavg()[0],
        "project": {"seconds": project_s, "events_per_s": events / project_s, "cpu_s": project_cpu},
        "rebuild": {"seconds": rebuild_s, "events_per_s": events / rebuild_s, "cpu_s": rebuild_cpu,
                    "stages": result.seconds, "finish_steps": result.finish_steps},
        "ratio": project_s / rebuild_s,
        "fingerprints_equal": projected == rebuilt,
        "first_differing_run": next((r for r in runs if projected[r] != rebuilt[r]), None),
    }


def _print_rebuild(sets: list[tuple[str, dict[str, Any]]]) -> None:
    print(f"on {os.cpu_count()} cores; mhbp project = each log projected in turn (one process, one driver); "
          "rebuild = mhbp project --rebuild of all of them")
    print("| logs | events | nodes / rels | load | mhbp project: s (events/s, CPU s) | rebuild: s (events/s, CPU s) "
          "| ratio | fingerprints |")
    print("|---|---:|---:|---:|---:|---:|---:|---|")
    for name, r in sets:
        p, b = r["project"], r["rebuild"]
        print(f"| {name} ({r['logs']}) | {r['events']:,} | {r['nodes']:,} / {r['relationships']:,} "
              f"| {r['load_before']:.1f}→{r['load_after']:.1f} | {p['seconds']:.1f} ({p['events_per_s']:,.0f}, {p['cpu_s']:.0f}) "
              f"| {b['seconds']:.1f} ({b['events_per_s']:,.0f}, {b['cpu_s']:.0f}) | {r['ratio']:.1f}× "
              f"| {'equal' if r['fingerprints_equal'] else 'DIFFER: ' + str(r['first_differing_run'])} |")
    print()
    print("| logs | rebuild s: read logs | write files | importer process (import itself) | server stop (beside it) "
          "| server start | finish (runs, lists, schema, indexes) |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, r in sets:
        s, f = r["rebuild"]["stages"], r["rebuild"]["finish_steps"]
        steps = ", ".join(f"{f[k]:.1f}" for k in ("runs", "lists", "schema", "indexes"))
        print(f"| {name} | {s['read']:.1f} | {s['write']:.1f} | {s['import']:.1f} ({s['import_work']:.1f}) "
              f"| {s['stop']:.1f} | {s['start']:.1f} | {s['finish']:.1f} ({steps}) |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000])
    ap.add_argument("--per-event-prefix", type=int, default=5_000)
    ap.add_argument("--batch-size", type=int, default=2000)
    ap.add_argument("--logs", type=Path, nargs="+", action="append", metavar="LOG|DIR",
                    help="compare the bulk rebuild with mhbp project over these logs (repeat for another set)")
    ap.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    ap.add_argument("--memory-child", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.memory_child:
        memory_child(args.memory_child, args.batch_size)
        return
    if args.logs:
        sets = [(" ".join(str(p) for p in group), rebuild_vs_project(group)) for group in args.logs]
        _print_rebuild(sets)
        if args.json:
            print(json.dumps({"bench": "projection", "mode": "rebuild", "cores": os.cpu_count(),
                              "sets": [{"name": n, **r} for n, r in sets]}, sort_keys=True))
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
    memory = []
    for size in args.sizes:
        # as a module from the repository root, like the parent: it imports tests.factories
        out = subprocess.run([sys.executable, "-m", "bench.projection", "--memory-child", str(size),
                              "--batch-size", str(args.batch_size)],
                             capture_output=True, text=True, check=True, cwd=REPO_ROOT)
        m = json.loads(out.stdout.strip().splitlines()[-1])
        memory.append(m)
        print(f"| {m['events']:,} | {m['traced_peak_mb']:.1f} | {m['rss_before_mb']:.1f} | {m['rss_peak_mb']:.1f} |")
    if args.json:
        print(json.dumps({"bench": "projection", "mode": "batched", "cores": os.cpu_count(), "graph": GRAPH,
                          "load_before": load[0], "load_after": os.getloadavg()[0], "rows": rows, "memory": memory},
                         sort_keys=True))


if __name__ == "__main__":
    main()
