"""Decision Engine cycle latency as the graph grows, side by side with the thesis's fig. 37 query.

One synthetic run grows to each size in turn (10k, 100k, 1M nodes by default) with a recording's
mix of nodes per simulated second: one macro-action, about six perceptions of 26 motors, a
reward 60 % of the time (+0.5 painless, -0.5 pain, +10 tutor), and one State, all in one
State/Reward SEQUENCE chain. At each size it times ``DecisionEngine.cycle`` (median and p95 over
``--cycles`` cycles) and then the thesis's own path query (fig. 37: unbounded, undirected
``[:SEQUENCE*]`` with the DISTINCT post-filter) from the first of the same similar States and
from all of them, each under a transaction timeout. The synthetic run is deleted at the end (batched), also on Ctrl-C.

    NEO4J_URI=bolt://127.0.0.1:7687 NEO4J_USERNAME=neo4j NEO4J_PASSWORD=… \\
        .venv/bin/python bench/decision_latency.py [--sizes 10000,100000,1000000] [--cycles 30]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
import uuid
from collections import deque
from typing import Any

import neo4j
import numpy as np

from mhbp import cypher
from mhbp.config.model import RunConfig
from mhbp.engines.base import EngineContext
from mhbp.engines.decision import DecisionEngine
from mhbp.graphdb.read import GraphReader
from mhbp.graphdb.connect import open_driver, resolve_settings
from mhbp.ids import IdCounter
from projections.graph import ensure_schema

MOTORS = tuple(f"M{i:02d}" for i in range(26))
BATCH = 5000


class Synthetic:
    """Appends simulated seconds of nodes to one run, in batches."""

    def __init__(self, driver: neo4j.Driver, database: str, run_id: str, seed: int = 7) -> None:
        self.driver, self.database, self.run = driver, database, run_id
        self.rng = np.random.default_rng(seed)
        self.ids = IdCounter()
        self.nodes = 0
        self.second = 0
        self.latest: dict[str, float] = {}
        self.recent: deque[int] = deque(maxlen=100)
        self.tail: int | None = None

    def grow_to(self, target: int) -> None:
        rows: list[dict[str, Any]] = []
        pairs: list[list[int]] = []
        while self.nodes < target:
            self._second(rows, pairs)
            if len(rows) >= BATCH:
                self._write(rows, pairs)
                rows, pairs = [], []
        self._write(rows, pairs)

    def _second(self, rows: list[dict[str, Any]], pairs: list[list[int]]) -> None:
        t0 = self.second * 1_000_000_000
        self.second += 1
        action = self.ids.next()
        joint = MOTORS[int(self.rng.integers(len(MOTORS)))]
        calls = [{"function": "function_0007", "params": {"name": joint, "delta": round(float(self.rng.uniform(-0.5, 0.5)), 3)},
                  "enabled": True}] * int(self.rng.integers(1, 4))
        rows.append({"label": "Action", "id": action, "t_ns": t0, "engine": "babbling", "calls": json.dumps(calls),
                     "source": "", "parents": [], "cost": 0.0, "direction": "out"})
        for k in range(int(self.rng.integers(1, 12))):
            pid = self.ids.next()
            name = MOTORS[int(self.rng.integers(len(MOTORS)))]
            value = float(self.rng.uniform(-1.5, 1.5))
            self.latest[name] = value
            self.recent.appendleft(pid)
            rows.append({"label": "Perception", "id": pid, "t_ns": t0 + 50_000_000 * (k + 1), "name": name,
                         "value": value, "source": "motor", "action_id": action})
        if self.rng.random() < 0.6:
            rid = self.ids.next()
            kind = self.rng.random()
            value, source = (0.5, "painless") if kind < 0.5 else (-0.5, "pain") if kind < 0.9 else (10.0, "tutor")
            rows.append({"label": "Reward", "id": rid, "t_ns": t0 + 800_000_000, "value": value, "source": source,
                         "note": "", "action_id": action})
            self._link(pairs, rid)
        sid = self.ids.next()
        names = sorted(self.latest)
        rows.append({"label": "State", "id": sid, "t_ns": t0 + 900_000_000, "perception_ids": list(self.recent),
                     "names": names, "values": [self.latest[n] for n in names], "action_ids": [action]})
        self._link(pairs, sid)
        self.nodes = self.ids.peek - 1

    def _link(self, pairs: list[list[int]], node: int) -> None:
        if self.tail is not None:
            pairs.append([self.tail, node])
        self.tail = node

    def _write(self, rows: list[dict[str, Any]], pairs: list[list[int]]) -> None:
        if rows:
            self.driver.execute_query(cypher.load("decision_fixture_nodes"), {"run": self.run, "rows": rows},
                                      database_=self.database)
        if pairs:
            self.driver.execute_query(cypher.load("decision_fixture_chain"),
                                      {"run": self.run, "pairs": pairs, "rel": "SEQUENCE"}, database_=self.database)


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def thesis_query(driver: neo4j.Driver, database: str, run_id: str, starts: list[int], timeout: float) -> str:
    """Run fig. 37 once under a transaction timeout; the wall time or 'timed out after X s'."""
    query = neo4j.Query(cypher.load("decision_thesis_paths"), timeout=timeout)
    began = time.perf_counter()
    try:
        with driver.session(database=database, default_access_mode=neo4j.READ_ACCESS) as session:
            paths = session.run(query, {"run": run_id, "starts": starts}).single()["paths"]
    except (neo4j.exceptions.ClientError, neo4j.exceptions.TransientError) as exc:
        if "timeout" in str(exc).lower() or "terminated" in str(exc).lower():
            return f"timed out after {timeout:g} s"
        raise
    return f"{(time.perf_counter() - began) * 1000:.0f} ms ({paths} paths)"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default="10000,100000,1000000", help="node counts to grow the run to, ascending")
    parser.add_argument("--cycles", type=int, default=30, help="Decision Engine cycles timed at each size")
    parser.add_argument("--thesis-timeout", type=float, default=20.0, help="transaction timeout of the fig. 37 query, s")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]

    settings = resolve_settings(start_local=True)
    driver = open_driver(settings)
    database = settings.database
    run_id = f"bench-decision-{uuid.uuid4().hex[:10]}"
    ensure_schema(driver, database)  # the projector's constraints and indexes, as in a real run
    config = RunConfig()
    synthetic = Synthetic(driver, database, run_id)
    print(f"run {run_id}; decision config: max_hops={config.decision.max_hops}, threshold="
          f"{config.decision.similarity_threshold}, state_perceptions={config.decision.state_perceptions}")
    print(f"{'nodes':>9} | {'build s':>7} | {'similar':>7} | {'paths':>5} | {'cycle median':>12} | {'cycle p95':>9} | fig. 37, 1st start | fig. 37, all starts")
    try:
        for size in sizes:
            began = time.perf_counter()
            synthetic.grow_to(size)
            built = time.perf_counter() - began
            ctx = EngineContext(config=config, rng=np.random.default_rng(0), graph=GraphReader(driver, database, run_id),
                                body=None, ids=IdCounter(synthetic.ids.peek))  # type: ignore[arg-type]
            engine = DecisionEngine(ctx)
            engine.cycle(0, 0, ())  # warm the plan cache
            times = []
            for i in range(args.cycles):
                t = time.perf_counter()
                result = engine.cycle(synthetic.second * 1_000_000_000, i + 1, ())
                times.append((time.perf_counter() - t) * 1000)
            made = result.events[1]
            starts = list(made.similar_states)
            one = thesis_query(driver, database, run_id, starts[:1], args.thesis_timeout)
            every = thesis_query(driver, database, run_id, starts, args.thesis_timeout)
            print(f"{synthetic.nodes:>9} | {built:>7.1f} | {len(starts):>7} | {len(made.candidates):>5} | "
                  f"{statistics.median(times):>9.1f} ms | {percentile(times, 0.95):>6.1f} ms | {one} | {every}", flush=True)
    finally:
        with driver.session(database=database) as session:
            session.run(cypher.load("decision_fixture_delete"), {"run": run_id}).consume()
        driver.close()
        print(f"deleted synthetic run {run_id}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
