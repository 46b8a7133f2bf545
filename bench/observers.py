"""Cost of watching a run: a recording with no observer, an ``on_event`` observer and an
``on_physics_step`` observer (which makes the controller step MuJoCo one step at a time).

The three variants are recorded in turn, ``--repeat`` rounds interleaved, in this process, so the
ratios are measured side by side; each variant's log must have the same bytes as the plain one.
CPU time of this process is the measure (MuJoCo, engines, log, driver; the Neo4j server's own CPU
is not in it), wall time is shown too.

    .venv/bin/python bench/observers.py [--experiment experiment-05] [--sim-seconds 10] [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path


class _Events:
    def __init__(self) -> None:
        self.seen = 0

    def on_event(self, index: int, event: object) -> None:
        self.seen += 1


class _Steps:
    def __init__(self) -> None:
        self.seen = 0

    def on_physics_step(self, controller: object) -> None:
        self.seen += 1


VARIANTS = {"none": lambda: [], "on_event": lambda: [_Events()], "on_physics_step": lambda: [_Steps()]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="experiment-05")
    parser.add_argument("--sim-seconds", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from rich.progress import Progress

    from mhbp.graphdb.connect import open_driver, resolve_settings
    from mhbp.run.record import record, resolve_config
    from projections.fingerprint import graph_drop

    settings = resolve_settings()
    driver = open_driver(settings)
    config = resolve_config(args.experiment, sim_seconds=args.sim_seconds, tutor="scripted")
    cpu: dict[str, list[float]] = {name: [] for name in VARIANTS}
    wall: dict[str, list[float]] = {name: [] for name in VARIANTS}
    seen: dict[str, int] = {}
    reference: bytes | None = None
    try:
        with tempfile.TemporaryDirectory() as tmp, Progress(transient=True) as progress:
            task = progress.add_task("recording", total=args.repeat * len(VARIANTS))
            for _ in range(args.repeat):
                for name, make in VARIANTS.items():
                    observers = make()
                    out = Path(tmp) / f"{name}.mcap"
                    t0, c0 = time.perf_counter(), time.process_time()
                    result = record(config, args.seed, out=out, driver=driver, database=settings.database,
                                    handle_sigint=False, observers=observers)
                    wall[name].append(time.perf_counter() - t0)
                    cpu[name].append(time.process_time() - c0)
                    seen[name] = observers[0].seen if observers else 0
                    graph_drop(driver, settings.database, result.header.run_id)
                    data = out.read_bytes()
                    reference = data if reference is None else reference
                    if data != reference:
                        raise SystemExit(f"the {name} variant wrote other bytes than the plain recording")
                    progress.advance(task)
    finally:
        driver.close()

    base = statistics.median(cpu["none"])
    rows = {}
    print(f"{args.experiment}, {args.sim_seconds:g} s simulated, seed {args.seed}, {args.repeat} rounds (medians)")
    print(f"{'observer':<17}{'CPU s':>8}{'wall s':>8}{'CPU ratio':>11}{'calls':>9}")
    for name in VARIANTS:
        c, w = statistics.median(cpu[name]), statistics.median(wall[name])
        rows[name] = {"cpu_s": round(c, 3), "wall_s": round(w, 3), "cpu_ratio": round(c / base, 3), "calls": seen[name]}
        print(f"{name:<17}{c:>8.2f}{w:>8.2f}{c / base:>11.2f}{seen[name]:>9}")
    print("all variants wrote identical bytes")
    if args.json:
        print(json.dumps({"experiment": args.experiment, "sim_seconds": args.sim_seconds, "repeat": args.repeat,
                          "identical_bytes": True, "variants": rows}))


if __name__ == "__main__":
    main()
