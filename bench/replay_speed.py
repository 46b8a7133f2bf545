"""Replay against recording of the same log, side by side in one process.

For each shipped log (``data/logs/<experiment>.mcap``, or the ones named), alternating: replay it
(the check ``mhbp replay`` and the reproducibility tests do; no graph, so no Neo4j) and record the
same run again into a temporary file with each ``--graph`` mode asked for (``live``, the default of
``mhbp record``, writes the Neo4j graph behind the log; ``none`` writes only the log and needs no
server). Prints wall and CPU time of each and the speed-up of replay over each recording
(``record_over_replay_<mode>`` = record wall ÷ replay wall; the target is ≥ 1.3 against ``live``).
The Neo4j server's own CPU is not in the CPU columns. The last lines are the totals over all logs
and the load average before and after (the machine may be shared).

    .venv/bin/python bench/replay_speed.py [EXPERIMENT ...] [--graph live,none] [--json]

With ``--graph none`` no Neo4j is opened at all.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path


def main() -> None:
    from mhbp.replay.shipped import SEED, SHIPPED, shipped_path

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiments", nargs="*", default=list(SHIPPED))
    parser.add_argument("--graph", default="live,none", help="the recordings' --graph modes, comma-separated (live, after, none)")
    parser.add_argument("--json", action="store_true", help="end with one JSON object on the last line")
    args = parser.parse_args()
    modes = [m.strip() for m in args.graph.split(",") if m.strip()]

    from mhbp.replay.run import replay
    from mhbp.run.record import record, resolve_config

    driver = database = None
    if any(m != "none" for m in modes):
        from mhbp.graphdb.connect import open_driver, resolve_settings  # deferred: only a graph mode needs Neo4j
        from projections.fingerprint import graph_drop

        settings = resolve_settings()
        driver, database = open_driver(settings), settings.database
    load_before = os.getloadavg()
    header = f"{'experiment':<15}{'events':>7}{'replay s':>10}{'cpu':>6}" + "".join(
        f"{'rec ' + m + ' s':>13}{'cpu':>6}{'speed-up':>9}" for m in modes) + "  match"
    print(header)
    rows, totals = [], {"replay": 0.0, **{m: 0.0 for m in modes}}
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for name in args.experiments:
                path = shipped_path(name)
                t0, c0 = time.perf_counter(), time.process_time()
                result = replay(path)
                replay_wall, replay_cpu = time.perf_counter() - t0, time.process_time() - c0
                totals["replay"] += replay_wall
                row = {"experiment": name, "events": result.logged, "replay_s": round(replay_wall, 3),
                       "replay_cpu_s": round(replay_cpu, 3), "match": result.ok}
                config = resolve_config(name, sim_seconds=SHIPPED[name], tutor="scripted")
                line = f"{name:<15}{result.logged:>7}{replay_wall:>10.2f}{replay_cpu:>6.2f}"
                for mode in modes:
                    out = Path(tmp) / f"{name}-{mode}.mcap"
                    t0, c0 = time.perf_counter(), time.process_time()
                    rec = record(config, SEED, out=out, graph=mode, driver=driver, database=database, handle_sigint=False)
                    record_wall, record_cpu = time.perf_counter() - t0, time.process_time() - c0
                    if mode != "none":
                        graph_drop(driver, database, rec.header.run_id)
                    same = out.read_bytes() == path.read_bytes()
                    out.unlink()
                    totals[mode] += record_wall
                    row.update({f"record_{mode}_s": round(record_wall, 3), f"record_{mode}_cpu_s": round(record_cpu, 3),
                                f"record_over_replay_{mode}": round(record_wall / replay_wall, 3), f"same_bytes_{mode}": same})
                    line += f"{record_wall:>13.2f}{record_cpu:>6.2f}{record_wall / replay_wall:>9.2f}"
                rows.append(row)
                print(line + f"  {'yes' if result.ok else 'NO: ' + result.difference.describe()}", flush=True)
    finally:
        if driver is not None:
            driver.close()
    load_after = os.getloadavg()
    print(f"total replay wall time of {len(args.experiments)} logs: {totals['replay']:.1f} s; "
          + "; ".join(f"record --graph {m}: {totals[m]:.1f} s (replay {totals[m] / totals['replay']:.2f}x faster)" for m in modes))
    print(f"load average before {load_before}, after {load_after}")
    if args.json:
        figures = {
            "logs": rows,
            "replay_seconds": round(totals["replay"], 2),
            **{f"record_{m}_seconds": round(totals[m], 2) for m in modes},
            **{f"record_over_replay_{m}": round(totals[m] / totals["replay"], 3) for m in modes},
            "all_match": all(r["match"] for r in rows),
            "cpus": os.cpu_count(),
            "loadavg_before": [round(x, 2) for x in load_before],
            "loadavg_after": [round(x, 2) for x in load_after],
        }
        print(json.dumps(figures))


if __name__ == "__main__":
    main()
