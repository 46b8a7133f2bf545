"""Each experiment's thesis claim (mhbp/report/thesis_claims.py) on seeds 1-5, not only the
shipped seed: every experiment is recorded at its shipped length (mhbp/replay/shipped.py) with the
scripted tutor for each seed, judged, and its live graph dropped again.

    .venv/bin/python bench/thesis_seeds.py [--only experiment-08 …] [--seeds 1 2 3 4 5]
                                           [--sim-seconds S] [--keep DIR] [--json]

Prints one line per experiment (the verdict per seed, how many hold) and, with --json, one JSON
object as the last line. Exits 1 when an experiment holds on fewer than 4 of 5 seeds.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=None, help="experiments (default: all shipped)")
    parser.add_argument("--seeds", nargs="*", type=int, default=[1, 2, 3, 4, 5])
    parser.add_argument("--sim-seconds", type=float, default=None, help="override the shipped lengths")
    parser.add_argument("--keep", type=Path, default=None, help="keep the logs in this folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from rich.progress import Progress

    from mhbp.graphdb.connect import driver_or_open
    from mhbp.replay.shipped import SHIPPED, select
    from mhbp.report.thesis_claims import verdict_of_log
    from mhbp.run.record import record, resolve_config
    from projections.fingerprint import graph_drop

    names = select(args.only)
    driver, database, own = driver_or_open(None, None)
    results: dict[str, dict] = {}
    need = max(1, len(args.seeds) - 1)
    with tempfile.TemporaryDirectory() as tmp, Progress() as progress:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        task = progress.add_task("recording", total=len(names) * len(args.seeds))
        for name in names:
            seconds = args.sim_seconds or SHIPPED[name]
            rows = []
            for seed in args.seeds:
                progress.update(task, description=f"{name} seed {seed}")
                config = resolve_config(name, sim_seconds=seconds, tutor="scripted")
                out = folder / f"{name}-s{seed}.mcap"
                wall0 = time.perf_counter()
                result = record(config, seed, out=out, driver=driver, database=database, handle_sigint=False)
                wall = time.perf_counter() - wall0
                graph_drop(driver, database, result.header.run_id)
                _, verdict = verdict_of_log(out)
                rows.append({"seed": seed, "holds": bool(verdict and verdict.holds),
                             "evidence": verdict.evidence if verdict else "no claim", "wall_s": round(wall, 2),
                             "kib": round(out.stat().st_size / 1024, 1)})
                progress.advance(task)
            held = sum(r["holds"] for r in rows)
            results[name] = {"sim_seconds": seconds, "held": held, "of": len(rows), "robust": held >= need, "seeds": rows}
            marks = " ".join(("✔" if r["holds"] else "✘") + str(r["seed"]) for r in rows)
            progress.console.print(f"{name:14s} {seconds:5.0f} s  {marks}  {held}/{len(rows)}")
            for r in rows:
                progress.console.print(f"    seed {r['seed']}: {'✔' if r['holds'] else '✘'} {r['evidence']}  "
                                       f"({r['wall_s']:.1f} s wall, {r['kib']:.0f} KiB)")
    if own:
        driver.close()
    if args.json:
        print(json.dumps({"need": need, "experiments": results}, sort_keys=True))
    raise SystemExit(0 if all(r["robust"] for r in results.values()) else 1)


if __name__ == "__main__":
    main()
