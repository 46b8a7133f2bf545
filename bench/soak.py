"""Soak: one long recording (experiment 11, scripted tutor), its speed and memory over simulated time.

    nice .venv/bin/python bench/soak.py [--sim-seconds 10800] [--seed 1] [--window 60]
                                        [--wall-limit SECONDS] [--png soak.png] [--json]

Records ``--sim-seconds`` of experiment 11 with the defaults (all engines, live graph) into a
temporary log, against the Neo4j named by ``NEO4J_*`` (or the local one). Every ``--window``
simulated seconds it notes the wall clock and this process's RSS; every Decision cycle's wall
time is measured around the agent's cycle (graph sync, the engine's queries, its events). It prints

* the real-time factor (simulated ÷ wall seconds) of the first and of the last 10 simulated
  minutes, and their ratio (target ≥ 0.8);
* peak RSS and how RSS grew per simulated hour;
* p50/p95 cycle latency per simulated hour;

and writes a PNG of RTF and p95 cycle latency over simulated time. ``--wall-limit`` stops the
recording cleanly (as Ctrl-C would) after that many wall seconds, so a shared machine can bound
the run; the output then says how far it got. With ``--json`` the last line is one JSON object.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

TEN_MIN = 600.0


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def _p(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


class _CycleTimer:
    """Wraps the agent's Decision cycle (sync + queries + events) to time each one."""

    def __init__(self) -> None:
        self.samples: list[tuple[float, float]] = []
        """(simulated seconds, wall ms) per cycle."""

    def install(self) -> None:
        from mhbp.run import agent

        original = agent.Agent._cycle
        samples = self.samples

        def timed(self_: Any, now: int) -> None:
            start = time.perf_counter()
            original(self_, now)
            samples.append((now / 1e9, 1000 * (time.perf_counter() - start)))

        agent.Agent._cycle = timed  # type: ignore[method-assign]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim-seconds", type=float, default=10800.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--experiment", default="experiment-11")
    parser.add_argument("--window", type=float, default=60.0, help="simulated seconds per sample (default 60)")
    parser.add_argument("--wall-limit", type=float, default=None, help="stop cleanly after this many wall seconds")
    parser.add_argument("--memory", default=None, help="[decision] memory (inproc|neo4j), when this mHBP's config has it")
    parser.add_argument("--png", type=Path, default=Path("soak.png"))
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from mhbp.graphdb.connect import open_driver, resolve_settings
    from mhbp.run.record import record, resolve_config
    from projections.fingerprint import graph_drop

    timer = _CycleTimer()
    timer.install()
    settings = resolve_settings()
    driver = open_driver(settings)
    config = resolve_config(args.experiment, sim_seconds=args.sim_seconds, tutor="scripted")
    extra: dict[str, Any] = {}
    if args.memory is not None:
        if not hasattr(config.decision, "memory"):
            raise SystemExit("this mHBP's config has no [decision] memory setting yet")
        config = dataclasses.replace(config, decision=dataclasses.replace(config.decision, memory=args.memory))
    marks: list[tuple[float, float, float]] = [(0.0, 0.0, _rss_mb())]
    """(simulated s, wall s since start, RSS MB) at each window boundary."""
    wall0 = [time.perf_counter()]
    stop_at = None if args.wall_limit is None else args.wall_limit
    progress = Progress(TextColumn("[bold]soak"), BarColumn(), TextColumn("{task.fields[sim]:>8.0f}/{task.total:.0f} s sim"),
                        TextColumn("RTF {task.fields[rtf]:>5.1f}"), TimeElapsedColumn())
    task = progress.add_task("soak", total=args.sim_seconds, sim=0.0, rtf=0.0)

    def on_step(stats: Any) -> None:
        sim = stats.sim_ns / 1e9
        if sim - marks[-1][0] >= args.window:
            wall = time.perf_counter() - wall0[0]
            last = marks[-1]
            marks.append((sim, wall, _rss_mb()))
            rtf = (sim - last[0]) / (wall - last[1]) if wall > last[1] else 0.0
            progress.update(task, completed=sim, sim=sim, rtf=rtf)

    def stop() -> bool:
        return stop_at is not None and time.perf_counter() - wall0[0] > stop_at

    try:
        with progress, tempfile.TemporaryDirectory(prefix="mhbp-soak-") as tmp:
            wall0[0] = time.perf_counter()
            result = record(config, args.seed, out=Path(tmp) / "soak.mcap", driver=driver, database=settings.database,
                            on_step=on_step, stop=stop, handle_sigint=False, **extra)
            total_wall = time.perf_counter() - wall0[0]
            sim_end = result.stats.sim_ns / 1e9
            marks.append((sim_end, total_wall, _rss_mb()))
            graph_drop(driver, settings.database, result.header.run_id)
    finally:
        driver.close()

    def wall_at(sim: float) -> float:
        """Wall seconds when the recording reached ``sim`` (linear between window marks)."""
        for (s0, w0, _), (s1, w1, _) in zip(marks, marks[1:]):
            if s0 <= sim <= s1:
                return w0 if s1 == s0 else w0 + (w1 - w0) * (sim - s0) / (s1 - s0)
        return marks[-1][1]

    span = min(TEN_MIN, sim_end)
    rtf_first = span / wall_at(span) if wall_at(span) > 0 else float("nan")
    tail_wall = total_wall - wall_at(sim_end - span)
    rtf_last = span / tail_wall if tail_wall > 0 else float("nan")
    peak_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    hours = max(1, int(-(-sim_end // 3600)))
    per_hour: dict[str, dict[str, float]] = {}
    for h in range(hours):
        lat = [ms for s, ms in timer.samples if h * 3600 <= s < (h + 1) * 3600]
        rss = [m[2] for m in marks if h * 3600 <= m[0] < (h + 1) * 3600]
        per_hour[str(h + 1)] = {
            "cycles": len(lat),
            "p50_ms": round(_p(lat, 0.5), 2),
            "p95_ms": round(_p(lat, 0.95), 2),
            "rss_mb_end": round(rss[-1], 1) if rss else float("nan"),
        }
    rss_growth = (marks[-1][2] - marks[1][2]) / ((sim_end - marks[1][0]) / 3600) if len(marks) > 2 and sim_end > marks[1][0] else float("nan")
    _plot(args.png, marks, timer.samples, args.window, args.experiment, sim_end, total_wall)

    print(f"{args.experiment}, seed {args.seed}: {sim_end:.0f} of {args.sim_seconds:.0f} s simulated in {total_wall:.0f} s wall "
          f"({result.stats.ended}); {result.stats.events} events, {result.stats.cycles} cycles")
    print(f"RTF first 10 min {rtf_first:.2f}, last 10 min {rtf_last:.2f}: ratio {rtf_last / rtf_first:.2f} (target >= 0.8)")
    print(f"RSS peak {peak_rss:.0f} MB; growth {rss_growth:.1f} MB per simulated hour")
    for h, row in per_hour.items():
        print(f"  hour {h}: {row['cycles']:>6} cycles, p50 {row['p50_ms']:.1f} ms, p95 {row['p95_ms']:.1f} ms, RSS {row['rss_mb_end']:.0f} MB")
    print(f"plot: {args.png}")
    if args.json:
        print(json.dumps({
            "experiment": args.experiment, "seed": args.seed, "sim_seconds_asked": args.sim_seconds,
            "sim_seconds": round(sim_end, 1), "wall_seconds": round(total_wall, 1), "ended": result.stats.ended,
            "events": result.stats.events, "cycles": result.stats.cycles,
            "rtf_first_10min": round(rtf_first, 3), "rtf_last_10min": round(rtf_last, 3),
            "rtf_last_over_first": round(rtf_last / rtf_first, 3),
            "peak_rss_mb": round(peak_rss, 1), "rss_mb_per_sim_hour": round(rss_growth, 2),
            "p95_cycle_ms_per_sim_hour": {h: row["p95_ms"] for h, row in per_hour.items()},
            "per_sim_hour": per_hour, "wait_for_graph_seconds": round(result.flush_seconds, 1),
            "png": str(args.png),
        }, sort_keys=True))


def _plot(path: Path, marks: list[tuple[float, float, float]], cycles: list[tuple[float, float]], window: float,
          experiment: str, sim_end: float, wall: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    xs = [m[0] / 60 for m in marks[1:]]
    rtf = [(b[0] - a[0]) / (b[1] - a[1]) if b[1] > a[1] else float("nan") for a, b in zip(marks, marks[1:])]
    ax1.plot(xs, rtf, lw=1)
    ax1.set_ylabel("real-time factor")
    ax1.set_title(f"{experiment}: {sim_end:.0f} s simulated in {wall:.0f} s wall")
    ax1.grid(alpha=0.3)
    buckets: dict[int, list[float]] = {}
    for s, ms in cycles:
        buckets.setdefault(int(s // window), []).append(ms)
    keys = sorted(buckets)
    ax2.plot([(k + 0.5) * window / 60 for k in keys], [_p(buckets[k], 0.95) for k in keys], lw=1, label="p95")
    ax2.plot([(k + 0.5) * window / 60 for k in keys], [statistics.median(buckets[k]) for k in keys], lw=1, label="p50")
    ax2.set_ylabel("cycle latency (ms)")
    ax2.legend()
    ax2.grid(alpha=0.3)
    ax3.plot([m[0] / 60 for m in marks], [m[2] for m in marks], lw=1)
    ax3.set_ylabel("RSS (MB)")
    ax3.set_xlabel("simulated minutes")
    ax3.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
