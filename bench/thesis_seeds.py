"""Each experiment's thesis claim (mhbp/report/thesis_claims.py) over many seeds, not only the
shipped seed: what ``mhbp verify-thesis --seeds`` measures (mhbp/report/claims_run.py), with the
wall time of each length beside it.

    .venv/bin/python bench/thesis_seeds.py [--only experiment-08 …] [--seeds 0-9] [--length shipped|thesis|both]
                                           [--sim-seconds S] [--workers N] [--keep DIR] [--json]

Prints one line per experiment and length (held/seeds, the share's exact 95% interval, the
failing seeds) and, with --json, one JSON object as the last line. Exits 1 when an experiment
holds on fewer than 80% of the seeds. The logs go to a temporary folder unless --keep names one
(a --keep folder that holds them already is reused: nothing is recorded again).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=None, help="experiments (default: all shipped)")
    parser.add_argument("--seeds", default="0-9", help="a range and/or a list, e.g. 0-9 or 1,3,5-7")
    parser.add_argument("--length", default="shipped", help="shipped, thesis or both")
    parser.add_argument("--sim-seconds", type=float, default=None, help="one length for every experiment")
    parser.add_argument("--workers", type=int, default=1, help="1: in this process; more: a local Ray")
    parser.add_argument("--keep", type=Path, default=None, help="keep the logs (and claims.json) in this folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from mhbp.report.claims import DEFAULT_MIN_SHARE
    from mhbp.report.claims_run import plan_claims, run_claims, select_experiments
    from mhbp.sweep.tasks import parse_seeds

    plan = plan_claims(select_experiments(args.only), parse_seeds(args.seeds), length=args.length, sim_seconds=args.sim_seconds)
    with tempfile.TemporaryDirectory(prefix="mhbp-thesis-seeds-") as tmp:
        folder = args.keep or Path(tmp) / "claims"
        # one line per run and one per experiment and length as they finish
        result = run_claims(plan, folder, workers=args.workers, resume=True, min_share=DEFAULT_MIN_SHARE,
                            progress=False, echo=print)
        walls = {}  # wall time of recording each length's runs in this invocation (a kept log counts 0)
        for target in plan.targets:
            tasks = json.loads((folder / target.folder / "sweep.json").read_text())["tasks"]
            walls[target.label] = round(sum(t["wall_seconds"] or 0.0 for t in tasks), 1)
    print(f"{plan.tasks} run(s), {len(result.recorded)} recorded in {result.wall_seconds:.1f} s wall "
          f"(load {os.getloadavg()[0]:.1f})")
    if args.json:
        rows = [{"experiment": r.experiment, "length": r.length, "sim_seconds": r.sim_seconds, "held": r.share.held,
                 "of": r.share.n, "interval": [round(r.share.low, 4), round(r.share.high, 4)],
                 "failing_seeds": [v.seed for v in r.failing]} for r in result.claims.rows]
        print(json.dumps({"min_share": DEFAULT_MIN_SHARE, "seeds": list(plan.seeds), "experiments": rows,
                          "recorded": len(result.recorded), "wall_seconds": round(result.wall_seconds, 1),
                          "task_wall_seconds": walls}, sort_keys=True))
    raise SystemExit(1 if result.claims.below() else 0)


if __name__ == "__main__":
    main()
