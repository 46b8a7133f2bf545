"""Time on task of the benchmark's scripted agents, and the real-time factor of their runs.

Records each agent (default ``oracle`` and ``random-walk``) on ``--task`` for ``--episodes``
episodes and each seed of ``--seeds`` (``--graph none``: the engine agents read no graph; a Neo4j
is still needed for the run lease), scores every log with ``mhbp.tasks.measure`` and prints per
agent and seed the time on task, and per run the real-time factor (simulated ÷ wall seconds).
Side by side in the same process it times bare physics (``Controller.advance`` over the same
simulated time on a fresh body), so ``ratio_to_bare_physics`` = run RTF ÷ bare RTF.

    .venv/bin/python -m bench.task_agents [--task arm-over-head] [--episodes 10] [--seeds 1,2,3]
        [--agents oracle,random-walk] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path


def _bare_rtf(sim_seconds: float) -> float:
    from mhbp.body.controller import Controller
    from mhbp.body.model import load_body
    from mhbp.config.model import RunConfig

    controller = Controller(load_body("atlas"), RunConfig())
    start = time.perf_counter()
    controller.advance(sim_seconds)
    return sim_seconds / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="arm-over-head")
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--agents", default="oracle,random-walk")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from mhbp.benchmark.agents import benchmark_config
    from mhbp.run.record import record
    from mhbp.tasks.measure import episode_scores, time_on_task
    from recorders.reader import read_events

    seeds = [int(s) for s in args.seeds.split(",")]
    results: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for agent in args.agents.split(","):
            config = benchmark_config(args.task, agent, args.episodes * config_episode_minutes(args.task))
            per_seed, rtfs, ratios = {}, [], []
            for seed in seeds:
                out = Path(tmp) / f"{agent}-{seed}.mcap"
                result = record(config, seed, out=out, graph="none", handle_sigint=False,
                                run_id=f"bench-task-{agent}-{seed}")
                bare = _bare_rtf(config.run.sim_seconds)
                scores = episode_scores(read_events(out)[0])
                per_seed[seed] = {"episodes": len(scores), "time_on_task": time_on_task(scores)}
                rtfs.append(result.realtime_factor)
                ratios.append(result.realtime_factor / bare)
                print(f"{agent:12s} seed {seed}: {len(scores)} episodes, time on task "
                      f"{per_seed[seed]['time_on_task']:.3f}; RTF {result.realtime_factor:.1f} "
                      f"(bare physics {bare:.1f}, ratio {ratios[-1]:.3f})", flush=True)
            values = [v["time_on_task"] for v in per_seed.values()]
            results[agent] = {"seeds": per_seed, "time_on_task_mean": statistics.fmean(values),
                              "rtf_median": statistics.median(rtfs),
                              "ratio_to_bare_physics_median": statistics.median(ratios)}
            print(f"{agent:12s} mean time on task {results[agent]['time_on_task_mean']:.3f} over seeds {seeds}; "
                  f"median RTF {results[agent]['rtf_median']:.1f}, ratio to bare physics "
                  f"{results[agent]['ratio_to_bare_physics_median']:.3f}")
    if args.json:
        print(json.dumps({"task": args.task, "episodes": args.episodes, "agents": results}, sort_keys=True))


def config_episode_minutes(task: str) -> float:
    """Minutes of one episode of ``task`` (its ``[task] episode_seconds``)."""
    from mhbp.benchmark.agents import benchmark_config

    return benchmark_config(task, "oracle", 1).task.episode_seconds / 60.0


if __name__ == "__main__":
    main()
