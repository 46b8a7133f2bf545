"""Why ``thesis`` is below ``random`` on arm-over-head: the thesis's agent beside two counterfactual
configs of the same engines, and beside babbling alone, measured side by side in one run.

Records ``--seeds`` × ``--minutes`` of each variant on ``--task`` (the benchmark's presets,
``mhbp.benchmark.agents.benchmark_config``; in-process memory, no graph), each from its log:

- ``thesis``: experiment 11's engines (babbling only on the Decision Engine's request, brainstorm,
  the Decision Engine, which perceives more when it cannot decide);
- ``thesis+babble``: the same with babbling on its own 1 s timer as well (``babbling.interval_seconds = 1``);
- ``thesis-perceive``: the same with the Decision Engine babbling instead of perceiving when it
  cannot decide (``decision.perceive_when_undecided = false``);
- ``random``: babbling alone every second (the benchmark's ``random``).

Prints per variant the time on task, the moving micro-actions per simulated minute, the babbled
moving macro-actions, the Decision Engine's outcomes and the share of seconds with the shoulder
raised (:mod:`mhbp.benchmark.anatomy`), and each variant's time on task ÷ ``random``'s. The thesis
engines are not changed: only config keys the thesis already has.

    nice .venv/bin/python -m bench.thesis_fallback [--task arm-over-head] [--seeds 0,1,2] [--minutes 10] [--json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

VARIANTS = {
    "thesis": ("thesis", {}),
    "thesis+babble": ("thesis", {"babbling": {"interval_seconds": 1.0}}),
    "thesis-perceive": ("thesis", {"decision": {"perceive_when_undecided": False}}),
    "random": ("random", {}),
}


def variant_config(task: str, name: str, minutes: float) -> Any:
    from mhbp.benchmark.agents import benchmark_config

    agent, changes = VARIANTS[name]
    config = benchmark_config(task, agent, minutes)
    for section, values in changes.items():
        config = dataclasses.replace(config, **{section: dataclasses.replace(getattr(config, section), **values)})
    return dataclasses.replace(config, experiment=f"{task}-{name.replace('+', '-plus-')}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="arm-over-head")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--keep", type=Path, default=None, help="keep the logs in this folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from mhbp.benchmark.anatomy import anatomy
    from mhbp.run.record import record
    from recorders.reader import read_events

    seeds = [int(s) for s in args.seeds.split(",")]
    names = args.variants.split(",")
    folder = args.keep or Path(tempfile.mkdtemp(prefix="thesis-fallback-"))
    folder.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Any]] = {}
    for name in names:
        for seed in seeds:
            out = folder / f"{name}-{seed}.mcap"
            cpu0 = time.process_time()
            record(variant_config(args.task, name, args.minutes), seed, out=out, graph="none", handle_sigint=False)
            events, _ = read_events(out)
            a = anatomy(events).to_json()
            moves = sum(a["moves"].values())
            results.setdefault(name, {})[str(seed)] = {
                "time_on_task": a["time_on_task"], "moves_per_minute": moves / args.minutes,
                "out_babbles": a["out_babbles"], "decision_outcomes": a["decision_outcomes"],
                "shoulder_raised_share": a["shoulder_raised_share"], "first_reward_s": a["first_reward_s"],
                "cpu_s": time.process_time() - cpu0,
            }
    summary: dict[str, Any] = {"task": args.task, "seeds": seeds, "minutes": args.minutes, "variants": results, "mean": {}}
    for name, by_seed in results.items():
        tot = statistics.fmean(r["time_on_task"] for r in by_seed.values())
        summary["mean"][name] = {"time_on_task": tot,
                                 "moves_per_minute": statistics.fmean(r["moves_per_minute"] for r in by_seed.values()),
                                 "shoulder_raised_share": statistics.fmean(r["shoulder_raised_share"] for r in by_seed.values())}
        print(f"\n{name}")
        for seed, r in by_seed.items():
            print(f"  seed {seed}: time on task {r['time_on_task']:.3f}; {r['moves_per_minute']:.0f} moves/min; "
                  f"{r['out_babbles']} babbled moving macro-actions; shoulder raised {r['shoulder_raised_share']:.3f} of "
                  f"the seconds; first reward {r['first_reward_s']} s; Decision Engine {r['decision_outcomes'] or '-'}")
        print(f"  mean time on task {tot:.3f}")
    base = summary["mean"].get("random", {}).get("time_on_task")
    if base:
        summary["ratio_to_random"] = {n: m["time_on_task"] / base for n, m in summary["mean"].items()}
        print("\ntime on task ÷ random's: " + ", ".join(f"{n} {r:.2f}" for n, r in summary["ratio_to_random"].items()))
    print(f"logs in {folder}")
    if args.json:
        print(json.dumps(summary, sort_keys=True))


if __name__ == "__main__":
    main()
