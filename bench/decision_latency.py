"""Decision Engine cycle latency as the episode memory grows, both memories side by side, with the thesis's fig. 37 query for contrast.

One seeded synthetic run (``tests/factories/synthetic.py``: macro-actions, perceptions, pain and
tutor rewards, a State every simulated second) grows to each size in turn (10k, 100k, 1M nodes by
default). Its events go through the real projectors: always the in-process episode memory, and,
for ``--memory neo4j`` or the fig. 37 contrast, the batched graph projector into Neo4j (the slow
part at 1M nodes: ``--no-thesis`` with ``--memory inproc`` needs no database at all). At each
size it times ``DecisionEngine.cycle`` on the in-process memory and, with ``--memory neo4j``, on
the Neo4j memory too, the two cycles alternating so both see the same load (median and p95 over
``--cycles`` cycles: the cycle's whole wall time in this process, and the CPU time this process
spent in it; on a loaded machine the wall time also counts waiting for a core; for ``neo4j`` the
server's CPU time per cycle, read from /proc for the local server, and the round trips per cycle).
Before timing, ``--warmup`` untimed cycles warm the caches and the server's plans; with ``neo4j``
the bench first waits (at most ``--settle-seconds``) for the server's background work after the
growth — index sampling, checkpoints, garbage collection, compiling — to fall under a tenth of a
core, and reports the rate it measured (a live recording pays that work too, but it is the
projector's, not the cycle's).
It checks that both memories' cycles give the same event bytes, then runs the thesis's own path
query (fig. 37: unbounded, undirected ``[:SEQUENCE*]`` with the DISTINCT post-filter) from the first
of the same similar States and from all of them, each under a server transaction timeout. The
synthetic run is deleted from Neo4j at the end (batched), also on Ctrl-C.

    .venv/bin/python -m bench.decision_latency --memory inproc|neo4j [--sizes 10000,100000,1000000]
        [--cycles 30] [--thesis/--no-thesis] [--thesis-timeout 20] [--json]

With ``--json`` the last line is ``{"memory": …, "cycles": …, "sizes": {"10000": {"nodes": …,
"inproc": {"p50_ms": …, "p95_ms": …, …}, "neo4j": {…}, "same_bytes": true, "load": […]}}}``.
"""

from __future__ import annotations

import argparse
import json
import os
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
from recorders.events import Event, RunStarted, encode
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
        if "MemoryPool" in (exc.code or "") or "memory" in str(exc).lower():  # the per-transaction cap stopped it
            return {"out_of_memory": exc.code or "transaction memory"}
        raise
    return {"ms": round((time.perf_counter() - began) * 1000, 1), "paths": int(paths)}


def _thesis_text(result: dict[str, Any]) -> str:
    if "ms" in result:
        return f"{result['ms']:.0f} ms ({result['paths']} paths)"
    if "timed_out_s" in result:
        return f"timed out after {result['timed_out_s']:g} s"
    if "out_of_memory" in result:
        return "stopped by the transaction memory cap"
    return result.get("skipped", "-")


def _terminate(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def server_cpu() -> Any:
    """A function giving the local Neo4j server's CPU seconds so far (from /proc), or None when the
    server is not this machine's local one (``NEO4J_URI`` set) or /proc cannot be read."""
    import os

    if os.environ.get("NEO4J_URI"):
        return None
    from mhbp.graphdb.conf import ServerConfig

    try:
        pid = int(json.loads(ServerConfig.from_env().state_file.read_text(encoding="utf-8"))["pid"])
        ticks = os.sysconf("SC_CLK_TCK")
        stat = Path(f"/proc/{pid}/stat")
        stat.read_text()
    except (OSError, ValueError, KeyError, TypeError):
        return None

    def seconds() -> float:
        fields = stat.read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / ticks  # utime + stime

    return seconds


def settle(cpu_of_server: Any, limit_s: float) -> float | None:
    """Wait (at most ``limit_s``) until the server's background work after the growth (index
    sampling, checkpoints, garbage collection, compiling) uses under a tenth of a core, measured
    over 2 s at a time; returns the last such rate in ms of CPU per second, None without /proc."""
    if cpu_of_server is None:
        return None
    deadline = time.perf_counter() + limit_s
    while True:
        before = cpu_of_server()
        time.sleep(2.0)
        rate = (cpu_of_server() - before) / 2.0 * 1000
        if rate < 100 or time.perf_counter() > deadline:
            return round(rate, 1)


def timed(samples: dict[str, list[float]], engine: DecisionEngine, now: int, cycle: int) -> Any:
    """One cycle, its wall and CPU time appended to ``samples``; returns its result."""
    t, c = time.perf_counter(), time.process_time()
    result = engine.cycle(now, cycle, ())
    samples["wall"].append((time.perf_counter() - t) * 1000)
    samples["cpu"].append((time.process_time() - c) * 1000)
    return result


def summary(samples: dict[str, list[float]]) -> dict[str, float]:
    return {"p50_ms": round(statistics.median(samples["wall"]), 2), "p95_ms": round(percentile(samples["wall"], 0.95), 2),
            "cpu_p50_ms": round(statistics.median(samples["cpu"]), 2),
            "cpu_p95_ms": round(percentile(samples["cpu"], 0.95), 2)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--memory", choices=("inproc", "neo4j"), default="inproc",
                        help="the episode memory to time: inproc alone, or neo4j beside inproc")
    parser.add_argument("--sizes", default="10000,100000,1000000", help="node counts to grow the run to, ascending")
    parser.add_argument("--cycles", type=int, default=30, help="Decision Engine cycles timed at each size")
    parser.add_argument("--thesis", action=argparse.BooleanOptionalAction, default=True,
                        help="also load the graph into Neo4j and run the thesis's fig. 37 query for contrast")
    parser.add_argument("--thesis-timeout", type=float, default=20.0, help="transaction timeout of the fig. 37 query, s")
    parser.add_argument("--budget-seconds", type=float, default=float("inf"),
                        help="stop growing when this much wall time has passed; the size then reached is measured "
                             "(marked 'truncated') and larger sizes are skipped")
    parser.add_argument("--settle-seconds", type=float, default=60.0,
                        help="after growing, wait at most this long for the server's background work to calm down "
                             "before timing (neo4j only)")
    parser.add_argument("--warmup", type=int, default=5, help="untimed cycles per memory before timing")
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
    memories: dict[str, Any] = {"inproc": inproc}
    projectors: list[Any] = [inproc]
    need_graph = args.memory == "neo4j" or args.thesis
    driver = database = graph_projector = None
    cpu_of_server = None
    if need_graph:
        from mhbp.graphdb.connect import open_driver, resolve_settings
        from mhbp.graphdb.read import GraphReader
        from projections.graph import GraphProjector

        settings = resolve_settings(start_local=True)
        driver, database = open_driver(settings), settings.database
        graph_projector = GraphProjector(driver, database)  # batched: DEFAULT_BATCH_SIZE graph events a transaction
        projectors.append(graph_projector)
        if args.memory == "neo4j":
            neo = Neo4jMemory(GraphReader(driver, database, run_id), sync=graph_projector.flush, window=d.state_perceptions)
            projectors.append(neo)
            memories["neo4j"] = neo
            cpu_of_server = server_cpu()
    growth = Growth(run_id, projectors)
    print(f"run {run_id}; memory {args.memory}; decision config: max_hops={d.max_hops}, threshold="
          f"{d.similarity_threshold}, state_perceptions={d.state_perceptions}, max_similar_states="
          f"{d.max_similar_states}, max_paths={d.max_paths}")
    header = (f"{'nodes':>9} | {'build s':>7} | {'memory':>6} | {'similar':>7} | {'paths':>5} | {'cycle p50':>9} | "
              f"{'cycle p95':>9} | {'CPU p50':>9} | {'CPU p95':>9} | server CPU | trips | load")
    results: dict[str, Any] = {}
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
            now = growth.last_t + 1_000_000_000
            engines = {kind: DecisionEngine(EngineContext(config=config, rng=np.random.default_rng(0), body=None,  # type: ignore[arg-type]
                                                          ids=IdCounter(growth.max_id + 1), memory=memory))
                       for kind, memory in memories.items()}
            background = settle(cpu_of_server, args.settle_seconds) if "neo4j" in memories else None
            warm = {kind: engine.cycle(now, 0, ()) for kind, engine in engines.items()}  # warm caches (and the server's plans)
            for _ in range(args.warmup - 1):
                for engine in engines.values():
                    engine.cycle(now, 0, ())
            samples = {kind: {"wall": [], "cpu": []} for kind in engines}
            last: dict[str, Any] = {}
            trips_before = memories["neo4j"].round_trips if "neo4j" in memories else 0
            server_seconds = 0.0
            for i in range(args.cycles):
                for kind, engine in engines.items():  # alternating, so both memories see the same load
                    before = cpu_of_server() if kind == "neo4j" and cpu_of_server else None
                    last[kind] = timed(samples[kind], engine, now, i + 1)
                    if before is not None:
                        server_seconds += cpu_of_server() - before
            made = last["inproc"].events[1]
            starts = list(made.similar_states)
            row: dict[str, Any] = {"nodes": growth.nodes, "build_s": round(built, 1), "similar": len(starts),
                                   "paths": len(made.candidates), "load": [round(x, 2) for x in os.getloadavg()]}
            for kind in engines:
                row[kind] = summary(samples[kind])
            if "neo4j" in engines:
                row["neo4j"]["round_trips_per_cycle"] = round((memories["neo4j"].round_trips - trips_before) / args.cycles, 2)
                if cpu_of_server is not None:
                    row["neo4j"]["server_cpu_ms_per_cycle"] = round(server_seconds * 1000 / args.cycles, 2)
                    row["neo4j"]["server_background_ms_per_s"] = background
                row["same_bytes"] = all(
                    [encode(e) for e in got["inproc"].events] == [encode(e) for e in got["neo4j"].events] for got in (warm, last)
                )
            if args.thesis:
                row["thesis_first_start"] = thesis_query(driver, database, run_id, starts[:1], args.thesis_timeout)
                row["thesis_all_starts"] = thesis_query(driver, database, run_id, starts, args.thesis_timeout)
            if not reached:
                row["truncated"] = f"--budget-seconds {args.budget_seconds:g} passed at {growth.nodes} nodes"
            results[str(size)] = row
            for kind in engines:
                r = row[kind]
                server = f"{r['server_cpu_ms_per_cycle']:>7.2f} ms" if "server_cpu_ms_per_cycle" in r else f"{'-':>10}"
                trips = f"{r['round_trips_per_cycle']:>5.2f}" if "round_trips_per_cycle" in r else f"{'-':>5}"
                print(f"{growth.nodes:>9} | {built:>7.1f} | {kind:>6} | {len(starts):>7} | {len(made.candidates):>5} | "
                      f"{r['p50_ms']:>6.2f} ms | {r['p95_ms']:>6.2f} ms | {r['cpu_p50_ms']:>6.2f} ms | "
                      f"{r['cpu_p95_ms']:>6.2f} ms | {server} | {trips} | {row['load'][0]:.1f}", flush=True)
            if "neo4j" in engines:
                print(f"{'':>9}   neo4j / inproc p95 {row['neo4j']['p95_ms'] / max(row['inproc']['p95_ms'], 1e-9):.1f}x; "
                      f"same bytes: {'yes' if row['same_bytes'] else 'NO'}; server background before timing: "
                      f"{background if background is not None else '-'} ms/s", flush=True)
            if args.thesis:
                print(f"{'':>9}   fig. 37 from the 1st start: {_thesis_text(row['thesis_first_start'])}; "
                      f"from all: {_thesis_text(row['thesis_all_starts'])}", flush=True)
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
        print(json.dumps({"memory": args.memory, "cycles": args.cycles, "sizes": results}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
