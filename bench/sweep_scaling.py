"""Sweep scaling: the same tasks in one process, on Ray with 1 worker and with 2, side by side.

    .venv/bin/python bench/sweep_scaling.py --json                 # 8 tasks of experiment-11, 240 s simulated each
    .venv/bin/python bench/sweep_scaling.py --sim-seconds 20 --json   # a quick look (tasks of a few seconds)

Prints the wall time of each way, ``speedup_2_workers`` (1 worker / 2 workers), the Ray overhead
(1 worker against the same tasks run one after another in this process, with and without Ray's
start-up), Ray's start-up itself, the mean task wall time, whether all three gave the same bytes,
and the load average before and after (the machine is shared). By default the tasks write no graph
(``--graph none``, as ``mhbp sweep --graph none``): no Neo4j is needed and the figures are the
sweep's own; with ``--graph live`` they write their live graph into the Neo4j that ``mhbp record``
uses, dropped at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiment", default="experiment-11")
    parser.add_argument("--tasks", type=int, default=8, help="tasks = seeds 0 … N-1")
    parser.add_argument("--sim-seconds", type=float, default=240.0)
    parser.add_argument("--graph", default="none", choices=("live", "after", "none"), help="each task's --graph (default none: no Neo4j)")
    parser.add_argument("--json", action="store_true", help="end with one JSON object on the last line")
    args = parser.parse_args()

    from mhbp.sweep import manifest as mf
    from mhbp.sweep.execute import run_in_process
    from mhbp.sweep.run import run_sweep, specs_for
    from mhbp.sweep.tasks import plan_sweep

    def say(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    plan = plan_sweep(args.experiment, list(range(args.tasks)), sim_seconds=args.sim_seconds)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="mhbp-bench-sweep-") as tmp:
        say(f"{len(plan.tasks)} tasks of {plan.base.experiment}, {args.sim_seconds:g} s simulated each; load {load_before}")
        start = time.perf_counter()
        outcomes = run_in_process(specs_for(plan, range(len(plan.tasks)), args.graph))
        in_process = time.perf_counter() - start
        failed = [o for o in outcomes if o.status != "done"]
        if failed:
            raise SystemExit(f"task {failed[0].run_id} failed in process: {failed[0].error}")
        reference = {o.run_id: o.log for o in outcomes}
        task_wall = [o.wall_seconds for o in outcomes]
        say(f"in one process: {in_process:.1f} s")
        walls, starts, identical = {}, {}, True
        for workers in (1, 2):
            out = Path(tmp) / f"w{workers}"
            start = time.perf_counter()
            result = run_sweep(plan, out, workers=workers, progress=False, echo=say, graph=args.graph)
            walls[workers] = time.perf_counter() - start
            starts[workers] = result.ray.start_seconds if result.ray else 0.0
            identical &= all(mf.log_path(out, r).read_bytes() == data for r, data in reference.items())
            say(f"ray, {workers} worker(s): {walls[workers]:.1f} s (start-up {starts[workers]:.1f} s)")
    load_after = os.getloadavg()
    if args.graph != "none":
        _drop_graphs([t.run_id for t in plan.tasks])
    figures = {
        "experiment": plan.base.experiment,
        "tasks": len(plan.tasks),
        "sim_seconds_per_task": args.sim_seconds,
        "graph": args.graph,
        "task_wall_seconds_mean": round(sum(task_wall) / len(task_wall), 2),
        "in_process_seconds": round(in_process, 2),
        "ray_1_worker_seconds": round(walls[1], 2),
        "ray_2_workers_seconds": round(walls[2], 2),
        "ray_start_seconds": [round(starts[1], 2), round(starts[2], 2)],
        "speedup_2_workers": round(walls[1] / walls[2], 3),
        "speedup_2_workers_without_start": round((walls[1] - starts[1]) / (walls[2] - starts[2]), 3),
        "speedup_2_workers_vs_in_process": round(in_process / walls[2], 3),
        "ray_overhead_1_worker": round(walls[1] / in_process - 1, 4),
        "ray_overhead_1_worker_without_start": round((walls[1] - starts[1]) / in_process - 1, 4),
        "logs_identical": identical,
        "cpus": os.cpu_count(),
        "loadavg_before": [round(x, 2) for x in load_before],
        "loadavg_after": [round(x, 2) for x in load_after],
    }
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:<40} {value}")


def _drop_graphs(run_ids: list[str]) -> None:
    from mhbp.graphdb.connect import open_driver, resolve_settings
    from projections.fingerprint import graph_drop

    settings = resolve_settings()
    driver = open_driver(settings)
    try:
        for run_id in run_ids:
            graph_drop(driver, settings.database, run_id)
    finally:
        driver.close()


if __name__ == "__main__":
    main()
