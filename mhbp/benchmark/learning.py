"""``mhbp benchmark learning``: record every (seed, agent) run through the sweep machinery, score
each log's episodes, and write ``summary.json``, ``summary.md`` and ``curves.png``.

The runs are sweep tasks (:mod:`mhbp.sweep`): one after another in this process with one worker,
on a local Ray with more (the same bytes either way), each log named by its run id next to
``sweep.json``; ``resume`` keeps every complete log whose header is the task's. Each run builds
no Neo4j graph (``--graph none``: the agents decide from the in-process memory; ``mhbp project``
builds a graph from any log later), so a benchmark needs no Neo4j server at all. The folder is
claimed for the whole benchmark (:func:`mhbp.outputs.claim_folder`: a second one into it at once
is refused). The three outputs are computed from the logs alone, all of them before the first is
written, so the same logs give the same files.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mhbp.benchmark import stats
from mhbp.benchmark.plan import OUTPUTS, BenchmarkPlan, check_folder, clear_folder
from mhbp.benchmark.plot import curves_png
from mhbp.benchmark.table import summary_markdown
from mhbp.errors import LogError
from mhbp.outputs import claim_folder
from mhbp.sweep import manifest as mf
from mhbp.sweep.run import SweepResult, run_sweep
from mhbp.tasks.measure import episode_scores
from recorders.reader import open_log


@dataclass
class BenchmarkResult:
    out_dir: Path
    sweep: SweepResult
    summaries: dict[str, stats.AgentSummary]
    files: list[Path]
    wall_seconds: float


def score_log(path: Path, agent: str, seed: int, *, minutes: int, episode_seconds: float) -> stats.SeedResult:
    """A finished log's per-run figures (its complete episodes only)."""
    reader = open_log(path)
    status = reader.status()
    if not status.complete or status.ended != "completed":
        raise LogError(f"{path}: not a completed run ({status.message})", hint="record it again with --resume")
    return stats.seed_result(agent, seed, episode_scores(reader.events()), minutes=minutes, episode_seconds=episode_seconds)


def summarise_folder(plan: BenchmarkPlan, out_dir: Path, *, progress: bool = False) -> dict[str, stats.AgentSummary]:
    """Score every task's log in ``out_dir`` and summarise per agent (in ``plan.agents`` order);
    ``progress`` shows a bar over the logs (reading a 30-minute log takes about a second)."""
    minutes = math.ceil(plan.minutes - 1e-9)
    results = []
    with _bar(progress, len(plan.sweep.tasks)) as advance:
        for task in plan.sweep.tasks:
            results.append(score_log(mf.log_path(out_dir, task.run_id), plan.agent_of(task), task.seed,
                                     minutes=minutes, episode_seconds=task.config.task.episode_seconds))
            advance()
    order = {name: i for i, name in enumerate(plan.agents)}
    results.sort(key=lambda r: (order[r.agent], r.seed))
    return stats.summarise(results)


@contextmanager
def _bar(enabled: bool, total: int) -> Iterator[Callable[[], None]]:
    """A rich bar "scoring" over ``total`` logs on stderr (a no-op when not ``enabled``)."""
    if not enabled:
        yield lambda: None
        return
    # deferred: rich only when a progress bar is asked for
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("[bold]scoring"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True)) as bar:
        task = bar.add_task("scoring", total=total)
        yield lambda: bar.advance(task)


def outputs(plan: BenchmarkPlan, summaries: dict[str, stats.AgentSummary]) -> dict[str, bytes]:
    """The bytes of ``summary.json``, ``summary.md`` and ``curves.png``."""
    doc = stats.summary_json(summaries, task=plan.task, tier=plan.tier, minutes=plan.minutes,
                             seeds=list(plan.seeds), agents_run=list(plan.agents),
                             runs={plan.agent_of(t) + f"/{t.seed}": mf.log_path(Path("."), t.run_id).name for t in plan.sweep.tasks})
    return {
        OUTPUTS[0]: (json.dumps(doc, indent=1) + "\n").encode(),
        OUTPUTS[1]: summary_markdown(plan, summaries).encode(),
        OUTPUTS[2]: curves_png(summaries, task=plan.task, minutes=plan.minutes),
    }


def run_benchmark(
    plan: BenchmarkPlan,
    out_dir: Path,
    *,
    workers: int = 1,
    resume: bool = False,
    force: bool = False,
    progress: bool = True,
    echo: Callable[[str], None] = print,
    stop: Callable[[], bool] | None = None,
) -> BenchmarkResult:
    """Record the plan's runs into ``out_dir`` (see the module docstring) and write the three outputs."""
    start = time.perf_counter()
    out_dir = Path(out_dir)
    check_folder(out_dir, resume=resume, force=force)
    with claim_folder(out_dir, LogError, what="benchmark"):
        check_folder(out_dir, resume=resume, force=force)  # again, now that no other benchmark can change it
        if force:
            clear_folder(out_dir)
        sweep = run_sweep(plan.sweep, out_dir, workers=workers, resume=resume, progress=progress, echo=echo,
                          stop=stop, graph="none", in_process=workers == 1, label="benchmark", folder_claimed=True)
        summaries = summarise_folder(plan, out_dir, progress=progress)
        files = []
        for name, data in outputs(plan, summaries).items():
            mf.write_atomic(out_dir / name, data)
            files.append(out_dir / name)
    return BenchmarkResult(out_dir=out_dir, sweep=sweep, summaries=summaries, files=files,
                           wall_seconds=time.perf_counter() - start)


def headline(summary: stats.AgentSummary) -> str:
    """One line per agent for the terminal."""
    def ci(e: Any, sign: str = "") -> str:
        return "-" if e.mean is None else f"{e.mean:{sign}.3f} [{e.low:{sign}.3f}, {e.high:{sign}.3f}]"

    line = f"{summary.name:12s} AUC {ci(summary.auc)}  final {ci(summary.final)}  ≥0.85: {summary.seeds_final_at_least_085}/{len(summary.seeds)}"
    if summary.vs_control is not None and summary.name != stats.CONTROL:
        line += f"  AUC−control {ci(summary.vs_control['auc'], '+')}"
    return line
