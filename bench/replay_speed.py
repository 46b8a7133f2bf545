"""Replay cost of the shipped logs, and replay against recording side by side.

For each shipped log (``data/logs/<experiment>.mcap``, or the ones named), in this one process:
replays it (the check ``mhbp replay`` and the reproducibility tests do) and records the same run
again into a temporary file, alternating, and prints wall and CPU time of both and their ratio
(replay / record). A replay does the same simulation and graph work as a recording plus an
event-by-event comparison, so the ratio should be close to 1. The Neo4j server's own CPU is not in
the CPU columns. The last line is the total replay wall time of all logs (what CI spends).

    .venv/bin/python bench/replay_speed.py [EXPERIMENT ...]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path


def main() -> None:
    from mhbp.replay.shipped import SEED, SHIPPED, shipped_path

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiments", nargs="*", default=list(SHIPPED))
    args = parser.parse_args()

    from mhbp.graphdb.connect import open_driver, resolve_settings
    from mhbp.run.record import record, resolve_config
    from mhbp.replay.run import replay
    from projections.fingerprint import graph_drop

    settings = resolve_settings()
    driver = open_driver(settings)
    print(f"{'experiment':<15}{'sim s':>6}{'events':>7}{'KiB':>7}{'replay s':>10}{'cpu':>6}{'record s':>10}{'cpu':>6}{'ratio':>7}  match")
    total = 0.0
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for name in args.experiments:
                path = shipped_path(name)
                t0, c0 = time.perf_counter(), time.process_time()
                result = replay(path, driver=driver, database=settings.database)
                replay_wall, replay_cpu = time.perf_counter() - t0, time.process_time() - c0
                total += replay_wall
                config = resolve_config(name, sim_seconds=SHIPPED[name], tutor="scripted")
                t0, c0 = time.perf_counter(), time.process_time()
                rec = record(config, SEED, out=Path(tmp) / f"{name}.mcap", driver=driver, database=settings.database, handle_sigint=False)
                record_wall, record_cpu = time.perf_counter() - t0, time.process_time() - c0
                graph_drop(driver, settings.database, rec.header.run_id)
                print(
                    f"{name:<15}{SHIPPED[name]:>6.0f}{result.logged:>7}{path.stat().st_size / 1024:>7.1f}"
                    f"{replay_wall:>10.2f}{replay_cpu:>6.2f}{record_wall:>10.2f}{record_cpu:>6.2f}"
                    f"{replay_wall / record_wall:>7.2f}  {'yes' if result.ok else 'NO: ' + result.difference.describe()}"
                )
    finally:
        driver.close()
    print(f"total replay wall time of {len(args.experiments)} logs: {total:.1f} s")


if __name__ == "__main__":
    main()
