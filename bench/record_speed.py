"""Record throughput: simulated seconds per wall second with all engines running.

Records each experiment for ``--sim-seconds`` (default 60) with the scripted tutor, against the
Neo4j named by ``NEO4J_*`` (or the local one), and prints per run: wall time, the real-time factor,
the share of wall time spent in live graph flushes (Neo4j writes, server time included), this
process's CPU time (MuJoCo, engines, log, driver; the Neo4j server's own CPU is not in it), events
and decision cycles.
The runs happen one after the other in this process, so the ratios are measured side by side.

    .venv/bin/python bench/record_speed.py [--sim-seconds 60] [--seed 1] [EXPERIMENT ...]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiments", nargs="*", default=["baseline", "experiment-09", "experiment-11"])
    parser.add_argument("--sim-seconds", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    from mhbp.graphdb.connect import open_driver, resolve_settings
    from mhbp.run.record import record, resolve_config
    from projections.fingerprint import graph_drop

    settings = resolve_settings()
    driver = open_driver(settings)
    print(f"{'experiment':<15}{'sim s':>7}{'wall s':>8}{'RTF':>7}{'flush %':>9}{'CPU s':>7}{'sim/CPU':>8}{'events':>8}{'cycles':>8}{'decided':>8}{'actions':>8}")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for name in args.experiments:
                config = resolve_config(name, sim_seconds=args.sim_seconds, tutor="scripted")
                out = Path(tmp) / f"{name}.mcap"
                t0, c0 = time.perf_counter(), time.process_time()
                result = record(config, args.seed, out=out, driver=driver, database=settings.database)
                wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                s = result.stats
                print(
                    f"{name:<15}{s.sim_ns / 1e9:>7.1f}{wall:>8.2f}{result.realtime_factor:>7.2f}"
                    f"{100 * result.flush_seconds / result.wall_seconds:>8.1f}%{cpu:>7.2f}{s.sim_ns / 1e9 / cpu:>8.1f}{s.events:>8}{s.cycles:>8}"
                    f"{s.decisions_taken:>8}{sum(s.actions_by_engine.values()):>8}"
                )
                graph_drop(driver, settings.database, result.header.run_id)
    finally:
        driver.close()


if __name__ == "__main__":
    main()
