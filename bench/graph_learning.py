"""The graph engine learning a task beside other engine agents: time on task per simulated
minute, its area, and what the graph engine costs per tick.

Records ``--seeds`` × ``--minutes`` of each engine in ``--agents`` (default ``graph,qtable,mfec``)
alone on ``--task`` (default ``arm-over-head``; the engine agents' set-up of
``tests.factories.learner_runs.engine_task_config``), in-process memory, no graph; ``--set``
changes a graph setting. Every call of ``GraphEngine.tick`` is timed in CPU time, so its cost per
tick (ms; the ticks it decides on, not the ones it waits through) and its share of the run's CPU
are measured in the same run. Prints per agent and seed the time on task of each simulated minute
(complete episodes by the minute they start in, ``mhbp.tasks.measure.episode_scores``), the AUC
(the mean of that curve), the final time on task (last 15 episodes) and, per agent, the ratio
AUC(graph) ÷ AUC(agent) from the same seeds.

    nice .venv/bin/python -m bench.graph_learning [--task arm-over-head] [--seeds 1,2,3]
        [--minutes 10] [--agents graph,qtable,mfec] [--set radius=0.6 ...] [--keep DIR] [--json]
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

from bench.learners import per_minute


def _timed_tick(cls: Any, spent: list[int]) -> Any:
    original = cls.tick

    def tick(self: Any, now_ns: int) -> Any:
        t0 = time.process_time_ns()
        try:
            return original(self, now_ns)
        finally:
            spent.append(time.process_time_ns() - t0)

    cls.tick = tick
    return original


def _with_settings(config: Any, pairs: list[str]) -> Any:
    """``engines.graph.KEY=VALUE`` pairs applied to the graph engine's settings."""
    from mhbp.engines.graph import GraphConfig

    if not pairs:
        return config
    settings = config.engines.settings("graph") or GraphConfig()
    changes: dict[str, Any] = {}
    for pair in pairs:
        key, _, value = pair.partition("=")
        name = key.removeprefix("engines.graph.")
        kind = type(getattr(settings, name))
        changes[name] = kind(json.loads(value)) if kind is not tuple else tuple(json.loads(value))
    settings = dataclasses.replace(settings, **changes)
    tables = tuple((n, settings if n == "graph" else s) for n, s in config.engines.tables)
    if "graph" not in dict(tables):
        tables = (*tables, ("graph", settings))
    return dataclasses.replace(config, engines=dataclasses.replace(config.engines, tables=tables))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="arm-over-head")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--agents", default="graph,qtable,mfec")
    parser.add_argument("--set", action="append", default=[], help="a graph setting, KEY=VALUE (JSON value)")
    parser.add_argument("--keep", type=Path, default=None, help="keep the logs in this folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from mhbp.engines.graph import GraphEngine
    from mhbp.run.record import record
    from mhbp.tasks.measure import episode_scores
    from recorders.reader import read_events
    from tests.factories.learner_runs import engine_task_config

    seeds = [int(s) for s in args.seeds.split(",")]
    agents = args.agents.split(",")
    spent: list[int] = []
    _timed_tick(GraphEngine, spent)
    results: dict[str, dict[str, Any]] = {}
    folder = args.keep or Path(tempfile.mkdtemp(prefix="graph-learning-"))
    folder.mkdir(parents=True, exist_ok=True)
    runs = [(a, s) for a in agents for s in seeds]
    with Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.completed:.0f}/{task.total:.0f} s sim"),
                  TimeElapsedColumn()) as progress:
        for agent, seed in runs:
            config = engine_task_config(agent, 60 * args.minutes, args.task)
            if agent == "graph":
                config = _with_settings(config, args.set)
            bar = progress.add_task(f"{agent} seed {seed}", total=60 * args.minutes)
            out = folder / f"{agent}-{seed}.mcap"
            before = len(spent)
            cpu0, wall0 = time.process_time(), time.perf_counter()
            record(config, seed, out=out, graph="none", handle_sigint=False,
                   on_step=lambda st, b=bar: progress.update(b, completed=st.sim_ns / 1e9))
            cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
            events, _ = read_events(out)
            scores = episode_scores(events)
            ticks = [t for t in spent[before:] if t > 20_000]  # the ticks it waits through return at once
            curve = per_minute(scores, args.minutes)
            kept = [v for v in curve if v is not None]
            row = results.setdefault(agent, {})
            row[str(seed)] = {
                "per_minute": curve,
                "auc": statistics.fmean(kept) if kept else None,
                "final": statistics.fmean(s.time_on_task for s in scores[-15:]) if scores else None,
                "episodes": len(scores),
                "cpu_s": cpu, "wall_s": wall,
                "tick_ms_mean": statistics.fmean(ticks) / 1e6 if ticks else None,
                "tick_ms_p95": sorted(ticks)[int(0.95 * (len(ticks) - 1))] / 1e6 if ticks else None,
                "ticks": len(ticks),
                "engine_cpu_share": sum(ticks) / 1e9 / cpu if ticks and cpu else None,
            }
    summary: dict[str, Any] = {"task": args.task, "minutes": args.minutes, "seeds": seeds, "settings": args.set,
                               "agents": results}
    for agent, by_seed in results.items():
        print(f"\n{agent}")
        for seed, r in by_seed.items():
            curve = " ".join("  -  " if v is None else f"{100 * v:4.0f}%" for v in r["per_minute"])
            cost = f"; tick {r['tick_ms_mean']:.2f} ms (p95 {r['tick_ms_p95']:.2f}), {100 * r['engine_cpu_share']:.1f}% of CPU" \
                if r["tick_ms_mean"] is not None else ""
            print(f"  seed {seed}: {curve} | AUC {100 * r['auc']:.0f}% final {100 * r['final']:.0f}%; "
                  f"{r['cpu_s']:.0f} s CPU{cost}")
        finals = [r["final"] for r in by_seed.values() if r["final"] is not None]
        aucs = [r["auc"] for r in by_seed.values() if r["auc"] is not None]
        summary.setdefault("mean", {})[agent] = {
            "auc": statistics.fmean(aucs) if aucs else None, "final": statistics.fmean(finals) if finals else None,
            "seeds_final_at_least_085": sum(f >= 0.85 for f in finals)}
        m = summary["mean"][agent]
        print(f"  mean: AUC {100 * m['auc']:.0f}%, final {100 * m['final']:.0f}%; final >= 85% in "
              f"{m['seeds_final_at_least_085']} of {len(finals)} seeds")
    graph = summary["mean"].get("graph")
    for agent, m in summary["mean"].items():
        if graph and agent != "graph" and m["auc"]:
            summary.setdefault("auc_ratio_graph_to", {})[agent] = graph["auc"] / m["auc"]
            print(f"AUC graph ÷ {agent}: {graph['auc'] / m['auc']:.2f}")
    print(f"logs in {folder}")
    if args.json:
        print(json.dumps(summary, sort_keys=True))


if __name__ == "__main__":
    main()
