"""Decision Engine cycle latency as the episode memory grows, with the thesis's fig. 37 query for contrast.

One seeded synthetic run (``tests/factories/synthetic.py``: macro-actions, perceptions, pain and
tutor rewards, a State every simulated second) grows to each size in turn (10k, 100k, 1M nodes by
default). Its events go through the real projectors: always the in-process episode memory, and,
for ``--backend neo4j`` or the fig. 37 contrast, the batched graph projector into Neo4j (the slow
part at 1M nodes: ``--no-thesis`` with ``--backend inproc`` needs no database at all). At each
size it times ``DecisionEngine.cycle`` on the chosen backend (median and p95 over ``--cycles``
cycles, the cycle's whole wall time in this process, and the CPU time this process spent in it:
on a loaded machine the wall time also counts waiting for a core), then runs the thesis's own path query
(fig. 37: unbounded, undirected ``[:SEQUENCE*]`` with the DISTINCT post-filter) from the first of
the same similar States and from all of them, each under a server transaction timeout. The
synthetic run is deleted from Neo4j at the end (batched), also on Ctrl-C.

    .venv/bin/python bench/decision_latency.py --backend inproc|neo4j [--sizes 10000,100000,1000000]
        [--cycles 30] [--thesis/--no-thesis] [--thesis-timeout 20] [--json]

With ``--json`` the last line is ``{"backend": …, "sizes": {"10000": {"p50_ms": …, "p95_ms": …, …}}}``.
"""

from __future__ import annotations

import argparse
import json
import signal
import statistics
import sys
import time
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from mhbp.config.model import RunConfig
from mhbp.cypher import Queries
from mhbp.engines.base import EngineContext
from mhbp.engines.decision import DecisionEngine
from mhbp.engines.memory.inproc import InProcessMemory
from mhbp.engines.memory.neo4j import Neo4jMemory
from mhbp.ids import IdCounter
from projections.base import NODE_KINDS
from recorders.events import Event, RunStarted
from tests.factories import synthetic
from tests.factories.queries import TEST_QUERIES

BENCH_QUERIES = Queries(Path(__file__).resolve().parent / "cypher")
"""The benchmark's own statements (``bench/cypher/``: the thesis's query, for comparison only)."""

SEED = 7
NODE_EVENT_KINDS = frozenset(NODE_KINDS) - {RunStarted.KIND}


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


class Growth:
    """Feeds one endless synthetic stream to the projectors, a size at a time."""

    def __init__(self, run_id: str, projectors: list[Any]) -> None:
        self.stream: Iterator[Event] = synthetic.events(run_id, 10**12, seed=SEED, ended=False)
        self.projectors = projectors
        self.index = 0
        self.nodes = 0
        self.last_t = 0
        self.max_id = 0

    def grow_to(self, target: int, progress: Any = None, task: Any = None, deadline: float = float("inf")) -> bool:
        """Grow until ``target`` nodes (True) or the ``perf_counter`` deadline passes (False)."""
        while self.nodes < target:
            if self.nodes % 1000 == 0 and time.perf_counter() > deadline:
                break
            event = next(self.stream)
            for p in self.projectors:
                p.process_event(self.index, event)
            self.index += 1
            self.last_t = max(self.last_t, event.t_ns)
            if event.KIND in NODE_EVENT_KINDS:
                self.nodes += 1
                if progress is not None and self.nodes % 5000 == 0:
                    progress.update(task, completed=self.nodes)
            for name in ("action_id", "perception_id", "state_id", "reward_id"):
                value = getattr(event, name, None)
                if isinstance(value, int) and value > self.max_id:
                    self.max_id = value
        for p in self.projectors:
            if callable(getattr(p, "flush", None)):
                p.flush()
        if progress is not None:
            progress.update(task, completed=self.nodes)
        return self.nodes >= target


def thesis_query(driver: Any, database: str, run_id: str, starts: list[int], timeout: float) -> dict[str, Any]:
    """Fig. 37 once under a transaction timeout: ``{"ms", "paths"}`` or ``{"timed_out_s"}``."""
    import neo4j

    if not starts:
        return {"skipped": "no similar state"}
    query = neo4j.Query(BENCH_QUERIES.load("decision_thesis_paths"), timeout=timeout)
    began = time.perf_counter()
    try:
        with driver.session(database=database, default_access_mode=neo4j.READ_ACCESS) as session:
            paths = session.run(query, {"run": run_id, "starts": starts}).single()["paths"]
    except (neo4j.exceptions.ClientError, neo4j.exceptions.TransientError) as exc:
        if "timeout" in str(exc).lower() or "terminated" in str(exc).lower():
            return {"timed_out_s": timeout}
        raise
    return {"ms": round((time.perf_counter() - began) * 1000, 1), "paths": int(paths)}


def _thesis_text(result: dict[str, Any]) -> str:
    if "ms" in result:
        return f"{result['ms']:.0f} ms ({result['paths']} paths)"
    if "timed_out_s" in result:
        return f"timed out after {result['timed_out_s']:g} s"
    return result.get("skipped", "-")


def _terminate(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--backend", choices=("inproc", "neo4j"), default="inproc", help="the memory the engine reads")
    parser.add_argument("--sizes", default="10000,100000,1000000", help="node counts to grow the run to, ascending")
    parser.add_argument("--cycles", type=int, default=30, help="Decision Engine cycles timed at each size")
    parser.add_argument("--thesis", action=argparse.BooleanOptionalAction, default=True,
                        help="also load the graph into Neo4j and run the thesis's fig. 37 query for contrast")
    parser.add_argument("--thesis-timeout", type=float, default=20.0, help="transaction timeout of the fig. 37 query, s")
    parser.add_argument("--budget-seconds", type=float, default=float("inf"),
                        help="stop growing when this much wall time has passed; the size then reached is measured "
                             "(marked 'truncated') and larger sizes are skipped")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()
    try:
        sizes = [int(s) for s in args.sizes.split(",")]
    except ValueError:
        print(f"error: --sizes {args.sizes!r} must be whole numbers separated by commas, e.g. 10000,100000", file=sys.stderr)
        return 2
    if sizes != sorted(sizes) or any(s < 1 for s in sizes):
        print(f"error: --sizes {args.sizes!r} must be positive and ascending (the run grows)", file=sys.stderr)
        return 2
    if args.cycles < 1:
        print("error: --cycles must be at least 1", file=sys.stderr)
        return 2

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    config = RunConfig()
    d = config.decision
    run_id = f"bench-decision-{uuid.uuid4().hex[:10]}"
    inproc = InProcessMemory(window=d.state_perceptions)
    projectors: list[Any] = [inproc]
    need_graph = args.backend == "neo4j" or args.thesis
    driver = database = graph_projector = neo = None
    if need_graph:
        from mhbp.graphdb.connect import open_driver, resolve_settings
        from mhbp.graphdb.read import GraphReader
        from projections.graph import GraphProjector

        settings = resolve_settings(start_local=True)
        driver, database = open_driver(settings), settings.database
        graph_projector = GraphProjector(driver, database)  # batched: DEFAULT_BATCH_SIZE graph events a transaction
        projectors.append(graph_projector)
        neo = Neo4jMemory(GraphReader(driver, database, run_id), sync=graph_projector.flush, window=d.state_perceptions)
        projectors.append(neo)
    memory = inproc if args.backend == "inproc" else neo
    growth = Growth(run_id, projectors)
    print(f"run {run_id}; backend {args.backend}; decision config: max_hops={d.max_hops}, threshold="
          f"{d.similarity_threshold}, state_perceptions={d.state_perceptions}, max_similar_states="
          f"{d.max_similar_states}, max_paths={d.max_paths}")
    header = (f"{'nodes':>9} | {'build s':>7} | {'similar':>7} | {'paths':>5} | {'cycle p50':>9} | {'cycle p95':>9} | "
              f"{'CPU p50':>9} | {'CPU p95':>9} | fig. 37, 1st start | fig. 37, all starts")
    results: dict[str, Any] = {}
    lines: list[str] = []
    print(header, flush=True)
    signal.signal(signal.SIGTERM, _terminate)  # a killed run still deletes its synthetic graph
    deadline = time.perf_counter() + args.budget_seconds
    try:
        for size in sizes:
            began = time.perf_counter()
            with Progress(TextColumn(f"[bold]growing to {size:,} nodes"), BarColumn(), MofNCompleteColumn(),
                          TimeElapsedColumn(), transient=True) as progress:
                task = progress.add_task("grow", total=size)
                reached = growth.grow_to(size, progress, task, deadline)
            built = time.perf_counter() - began
            ctx = EngineContext(config=config, rng=np.random.default_rng(0), body=None,  # type: ignore[arg-type]
                                ids=IdCounter(growth.max_id + 1), memory=memory)
            engine = DecisionEngine(ctx)
            now = growth.last_t + 1_000_000_000
            engine.cycle(now, 0, ())  # warm caches (and the server's plans)
            times, cpu = [], []
            for i in range(args.cycles):
                t, c = time.perf_counter(), time.process_time()
                result = engine.cycle(now, i + 1, ())
                times.append((time.perf_counter() - t) * 1000)
                cpu.append((time.process_time() - c) * 1000)
            made = result.events[1]
            starts = list(made.similar_states)
            row: dict[str, Any] = {
                "nodes": growth.nodes, "build_s": round(built, 1), "similar": len(starts), "paths": len(made.candidates),
                "p50_ms": round(statistics.median(times), 2), "p95_ms": round(percentile(times, 0.95), 2),
                "cpu_p50_ms": round(statistics.median(cpu), 2), "cpu_p95_ms": round(percentile(cpu, 0.95), 2),
            }
            if need_graph:
                row["thesis_first_start"] = thesis_query(driver, database, run_id, starts[:1], args.thesis_timeout)
                row["thesis_all_starts"] = thesis_query(driver, database, run_id, starts, args.thesis_timeout)
            if not reached:
                row["truncated"] = f"--budget-seconds {args.budget_seconds:g} passed at {growth.nodes} nodes"
            results[str(size)] = row
            lines.append(f"{growth.nodes:>9} | {built:>7.1f} | {len(starts):>7} | {len(made.candidates):>5} | "
                         f"{row['p50_ms']:>6.2f} ms | {row['p95_ms']:>6.2f} ms | "
                         f"{row['cpu_p50_ms']:>6.2f} ms | {row['cpu_p95_ms']:>6.2f} ms | "
                         f"{_thesis_text(row.get('thesis_first_start', {}))} | {_thesis_text(row.get('thesis_all_starts', {}))}")
            print(lines[-1], flush=True)
            if not reached:
                print(f"budget reached at {growth.nodes} nodes; larger sizes skipped", flush=True)
                break
    finally:
        if driver is not None:
            with driver.session(database=database) as session:
                session.run(TEST_QUERIES.load("decision_fixture_delete"), {"run": run_id}).consume()
            driver.close()
            print(f"deleted synthetic run {run_id}")
    if args.json:
        print(json.dumps({"backend": args.backend, "cycles": args.cycles, "sizes": results}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
