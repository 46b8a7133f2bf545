"""The ``qtable`` and ``mfec`` learners on an episodic task: time on task per simulated minute.

Records ``--seeds`` × ``--minutes`` of each engine in ``--agents`` alone on ``--task`` (the
benchmark's preset, ``mhbp.benchmark.agents.benchmark_config``; in-process memory, no graph)
with its default ``[engines.<name>]`` settings, and prints per agent and seed the time
on task of each simulated minute (complete episodes by the minute they start in,
``mhbp.tasks.measure.episode_scores``), the early (first 3 minutes) and late (last 5 minutes)
means and their ratio late ÷ early, measured in the same run.

    nice .venv/bin/python -m bench.learners [--task arm-over-head] [--seeds 1,2,3] [--minutes 20]
        [--agents qtable,mfec] [--keep DIR] [--json]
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


def per_minute(scores: list[Any], minutes: float) -> list[float | None]:
    """Mean time on task of the complete episodes starting in each simulated minute."""
    out: list[float | None] = []
    for m in range(int(minutes)):
        inside = [s.time_on_task for s in scores if m * 60e9 <= s.start_ns < (m + 1) * 60e9]
        out.append(statistics.fmean(inside) if inside else None)
    return out


def _mean(values: list[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return statistics.fmean(kept) if kept else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="arm-over-head")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--minutes", type=float, default=20.0)
    parser.add_argument("--agents", default="qtable,mfec")
    parser.add_argument("--keep", type=Path, default=None, help="keep the logs in this folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from mhbp.benchmark.agents import benchmark_config
    from mhbp.registry import ENGINES
    from mhbp.run.record import record
    from mhbp.tasks.measure import episode_scores
    from recorders.reader import read_events

    seeds = [int(s) for s in args.seeds.split(",")]
    agents = args.agents.split(",")
    folder = args.keep or Path(tempfile.mkdtemp(prefix="learners-"))
    folder.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Any]] = {}
    settings: dict[str, Any] = {}
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                  TextColumn("{task.completed:.0f}/{task.total:.0f} s sim"), TimeElapsedColumn()) as progress:
        for agent in agents:
            for seed in seeds:
                config = benchmark_config(args.task, agent, args.minutes)
                settings[agent] = dataclasses.asdict(config.engines.settings(agent) or ENGINES.get(agent).Config())
                bar = progress.add_task(f"{agent} seed {seed}", total=60 * args.minutes)
                out = folder / f"{agent}-{seed}.mcap"
                cpu0 = time.process_time()
                record(config, seed, out=out, graph="none", handle_sigint=False,
                       on_step=lambda st, b=bar: progress.update(b, completed=st.sim_ns / 1e9))
                cpu = time.process_time() - cpu0
                events, _ = read_events(out)
                curve = per_minute(episode_scores(events), args.minutes)
                results.setdefault(agent, {})[str(seed)] = {
                    "per_minute": curve, "early": _mean(curve[:3]), "late": _mean(curve[-5:]), "cpu_s": cpu}
    summary: dict[str, Any] = {"task": args.task, "minutes": args.minutes, "seeds": seeds, "settings": settings,
                               "agents": results}
    for agent, by_seed in results.items():
        print(f"\n{agent}  {settings[agent]}")
        for seed, r in by_seed.items():
            curve = " ".join("  - " if v is None else f"{100 * v:3.0f}%" for v in r["per_minute"])
            print(f"  seed {seed}: {curve} | early {100 * r['early']:.0f}% late {100 * r['late']:.0f}%; {r['cpu_s']:.0f} s CPU")
        early = _mean([r["early"] for r in by_seed.values()])
        late = _mean([r["late"] for r in by_seed.values()])
        rises = sum(r["late"] > r["early"] for r in by_seed.values())
        summary.setdefault("mean", {})[agent] = {"early": early, "late": late,
                                                 "late_to_early": late / early if early else None,
                                                 "seeds_rising": rises}
        print(f"  mean: early {100 * early:.0f}%, late {100 * late:.0f}%, late ÷ early {late / early:.2f}; "
              f"late above early in {rises} of {len(by_seed)} seeds")
    print(f"logs in {folder}")
    if args.json:
        print(json.dumps(summary, sort_keys=True))


if __name__ == "__main__":
    main()
