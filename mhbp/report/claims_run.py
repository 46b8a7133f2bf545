"""``mhbp verify-thesis --seeds``: record each experiment over the seeds and judge every log.

Each experiment at each length is one sweep (:mod:`mhbp.sweep`) of the seeds with the scripted
tutor into its own folder, ``DIR/<experiment>-<S>s/`` (its logs, named by run id, and
``sweep.json``): one after another in this process with one worker, on a local Ray with more,
the same bytes either way, and no Neo4j graph (``--graph none``; ``mhbp project`` builds one from
any log later). ``--resume`` keeps every complete log whose header is the task's. When every
sweep is done, each log is judged by its experiment's claim and ``DIR/claims.json`` and
``DIR/claims.md`` are written (:mod:`mhbp.report.claims`).

Everything that can be refused (a name, a seed list, a length, a folder in the way) is refused
before the first recording, in one line.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mhbp.errors import ConfigError, LogError, did_you_mean
from mhbp.report.claims import (
    CLAIMS_JSON,
    CLAIMS_MD,
    LENGTHS,
    THESIS_SECONDS,
    ClaimRow,
    Claims,
    SeedVerdict,
    outputs,
)
from mhbp.sweep import manifest as mf
from mhbp.sweep.tasks import SweepPlan

TUTOR = "scripted"
"""Every shipped log has the scripted tutor; so has every run here."""


@dataclass(frozen=True)
class Target:
    """One experiment at one length: one sweep over the seeds."""

    experiment: str
    length: str
    """``shipped``, ``thesis`` or ``given``."""
    sim_seconds: float

    @property
    def folder(self) -> str:
        return f"{self.experiment}-{self.sim_seconds:g}s"

    @property
    def label(self) -> str:
        return f"{self.experiment} {self.sim_seconds:g} s"


@dataclass(frozen=True)
class ClaimsPlan:
    targets: tuple[Target, ...]
    seeds: tuple[int, ...]
    sweeps: tuple[SweepPlan, ...]
    """One per target, in the same order."""

    @property
    def tasks(self) -> int:
        return sum(len(s.tasks) for s in self.sweeps)


@dataclass
class ClaimsResult:
    out_dir: Path
    claims: Claims
    files: list[Path]
    recorded: list[str] = field(default_factory=list)
    """Run ids recorded by this invocation."""
    reused: list[str] = field(default_factory=list)
    """Run ids whose complete log was already there (``--resume``)."""
    wall_seconds: float = 0.0


def select_experiments(only: Sequence[str] | None) -> list[str]:
    """The experiments to verify, in thesis order; an unknown name is one line with "did you mean"."""
    from mhbp.replay.shipped import SHIPPED  # deferred: the shipped lengths load the recorder

    if not only:
        return list(SHIPPED)
    for name in only:
        if name not in SHIPPED:
            raise ConfigError(f"--only {name!r} is not an experiment{did_you_mean(name, list(SHIPPED))}",
                              hint="one of " + ", ".join(SHIPPED))
    twice = next((n for n in only if list(only).count(n) > 1), None)
    if twice is not None:
        raise ConfigError(f"--only {twice!r} is given twice")
    return [name for name in SHIPPED if name in only]


def targets(names: Sequence[str], length: str = "shipped", sim_seconds: float | None = None) -> list[Target]:
    """Each experiment's lengths: ``--sim-seconds`` for all, else the shipped one, the thesis's one
    (where it gave one; the shipped one otherwise) or both (each length once)."""
    from mhbp.replay.shipped import SHIPPED  # deferred: the shipped lengths load the recorder

    if length not in LENGTHS:
        raise ConfigError(f"--length {length!r} is not a length{did_you_mean(length, list(LENGTHS))}",
                          hint="one of " + ", ".join(LENGTHS))
    if sim_seconds is not None:
        if length != "shipped":
            raise ConfigError(f"--sim-seconds {sim_seconds:g} and --length {length} contradict each other",
                              hint="give one length for every experiment (--sim-seconds) or name the lengths (--length)")
        if isinstance(sim_seconds, bool) or not isinstance(sim_seconds, int | float) or not math.isfinite(sim_seconds) \
                or sim_seconds <= 0:
            raise ConfigError(f"--sim-seconds {sim_seconds!r} must be a positive number of simulated seconds",
                              hint="e.g. --sim-seconds 60")
        return [Target(n, "given", float(sim_seconds)) for n in names]
    out: list[Target] = []
    for name in names:
        shipped = Target(name, "shipped", SHIPPED[name])
        thesis = Target(name, "thesis", THESIS_SECONDS[name]) if name in THESIS_SECONDS else None
        if length == "shipped" or (length == "thesis" and thesis is None):
            out.append(shipped)
        elif length == "thesis":
            out.append(thesis)  # type: ignore[arg-type]
        else:
            out += [shipped] if thesis is None or thesis.sim_seconds == shipped.sim_seconds else [shipped, thesis]
    return out


def plan_claims(names: Sequence[str], seeds: Sequence[int], *, length: str = "shipped",
                sim_seconds: float | None = None) -> ClaimsPlan:
    """Every target's sweep plan (configs resolved, run ids derived): nothing is recorded yet."""
    from mhbp.sweep.tasks import plan_sweep  # deferred: planning loads the body

    chosen = targets(names, length, sim_seconds)
    sweeps = tuple(plan_sweep(t.experiment, list(seeds), sim_seconds=t.sim_seconds, tutor=TUTOR) for t in chosen)
    return ClaimsPlan(targets=tuple(chosen), seeds=tuple(seeds), sweeps=sweeps)


def check_out_dir(out_dir: Path, plan: ClaimsPlan, *, resume: bool) -> None:
    """Refuse a folder that is a file, holds something without ``--resume``, or holds another
    sweep (other seeds) where one of this plan's sweeps goes."""
    if out_dir.exists() and not out_dir.is_dir():
        raise LogError(f"-o {out_dir} is a file, not a folder", hint="give a folder for the logs and claims.json")
    if not out_dir.exists():
        return
    entries = sorted(p.name for p in out_dir.iterdir())
    if entries and not resume:
        shown = ", ".join(entries[:3]) + (" …" if len(entries) > 3 else "")
        raise LogError(f"-o {out_dir} is not empty ({len(entries)} entries: {shown})",
                       hint="add --resume to keep its complete logs and record only the rest, or give another folder")
    for target, sweep in zip(plan.targets, plan.sweeps):
        folder = out_dir / target.folder
        if folder.exists() and not folder.is_dir():
            raise LogError(f"{folder} is a file, not a sweep folder", hint="move it away or give another -o folder")
        if (folder / mf.MANIFEST).is_file():
            old = mf.load(folder)
            if old.get("plan") != mf.plan_id(sweep):
                had = ",".join(str(s) for s in old.get("seeds", [])) or "other"
                raise LogError(f"{folder} holds a sweep of other runs (seeds {had}, other config or versions)",
                               hint="give the same --seeds as before, or another -o folder")


class _Watch:
    """Polled by the sweep like Ctrl-C (it never asks to stop): reports each task that ended, read
    from the sweep's ``sweep.json`` (rewritten, atomically, whenever a task ends)."""

    def __init__(self, folder: Path, on_task: Callable[[dict[str, Any]], None]) -> None:
        self.path = folder / mf.MANIFEST
        self.on_task = on_task
        self.stamp: int | None = None
        self.seen: set[int] = set()

    def __call__(self) -> bool:
        try:
            stamp = self.path.stat().st_mtime_ns
        except FileNotFoundError:
            return False
        if stamp != self.stamp:
            self.stamp = stamp
            self.read()
        return False

    def read(self) -> None:
        try:
            tasks = json.loads(self.path.read_text(encoding="utf-8"))["tasks"]
        except (OSError, ValueError, KeyError):
            return
        for task in tasks:
            if task.get("status") in ("done", "failed") and task["index"] not in self.seen:
                self.seen.add(task["index"])
                self.on_task(task)


class _Bar:
    """One bar over every task of every sweep on a terminal (stderr), or one line per task."""

    def __init__(self, enabled: bool, total: int, echo: Callable[[str], None]) -> None:
        self.echo = echo
        self.total = total
        self.finished = 0
        self.bar = None
        if enabled:
            # deferred: rich only when a bar is shown
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self.bar = Progress(TextColumn("[bold]verify-thesis"), TextColumn("{task.description}"), BarColumn(),
                                MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                console=Console(stderr=True), transient=False)
            self.task = self.bar.add_task("", total=total)

    @contextmanager
    def shown(self) -> Iterator[_Bar]:
        if self.bar is None:
            yield self
            return
        with self.bar:
            yield self

    def line(self, text: str) -> None:
        if self.bar is not None:
            self.bar.console.print(text, markup=False, highlight=False)
        else:
            self.echo(text)

    def describe(self, text: str) -> None:
        if self.bar is not None:
            self.bar.update(self.task, description=text)

    def ended(self, target: Target, task: dict[str, Any]) -> None:
        self.finished += 1
        if self.bar is not None:
            self.bar.update(self.task, completed=self.finished)
            if task["status"] == "failed":
                self.line(f"failed: {target.label} seed {task['seed']}: {task.get('error')}")
            return
        how = "kept (complete log from an earlier run)" if task.get("reused") else (
            f"recorded in {task['wall_seconds']:.1f} s wall" if task["status"] == "done" else f"FAILED: {task.get('error')}")
        self.echo(f"[{self.finished}/{self.total}] {target.label} seed {task['seed']}: {how}")


def judge(target: Target, sweep: SweepPlan, folder: Path, out_dir: Path) -> ClaimRow:
    """Every seed's log of one target, judged by the experiment's claim."""
    from mhbp.report.thesis_claims import verdict_of_log  # deferred: reads the engines and projections

    verdicts = []
    for task in sweep.tasks:
        path = mf.log_path(folder, task.run_id)
        run, verdict = verdict_of_log(path)
        if run.header.run_id != task.run_id or verdict is None:
            raise LogError(f"{path}: not the run of {target.label} seed {task.seed}", hint="record it again: delete it and --resume")
        verdicts.append(SeedVerdict(seed=task.seed, holds=verdict.holds, evidence=verdict.evidence, run_id=task.run_id,
                                    log=str(path.relative_to(out_dir))))
    return ClaimRow(experiment=target.experiment, length=target.length, sim_seconds=target.sim_seconds,
                    verdicts=tuple(verdicts))


def row_line(row: ClaimRow, min_share: float) -> str:
    """``✔ experiment-09   60 s: 9/10 (0.90, 95% CI 0.55–1.00); fails on seed 3``."""
    mark = "✘" if row.below(min_share) else "✔"
    failing = row.failing
    fails = f"; fails on seed{'s' if len(failing) > 1 else ''} {', '.join(str(v.seed) for v in failing)}" if failing else ""
    return f"{mark} {row.experiment:14s} {row.length_text():>16s}: holds on {row.share.text()}{fails}"


def run_claims(
    plan: ClaimsPlan,
    out_dir: Path,
    *,
    workers: int = 1,
    resume: bool = False,
    min_share: float = 0.8,
    progress: bool = True,
    echo: Callable[[str], None] = print,
) -> ClaimsResult:
    """Record every target's sweep into ``out_dir`` (see the module docstring), judge, write the two files."""
    from mhbp.sweep.run import SweepFailed, SweepInterrupted, run_sweep  # deferred: the sweep driver loads the recorder
    from recorders.versions import current_versions

    start = time.perf_counter()
    out_dir = Path(out_dir)
    check_out_dir(out_dir, plan, resume=resume)
    out_dir.mkdir(parents=True, exist_ok=True)
    result = ClaimsResult(out_dir=out_dir, claims=Claims((), plan.seeds, min_share, TUTOR, {}), files=[])
    rows: list[ClaimRow] = []
    failed: list[str] = []
    bar = _Bar(progress, plan.tasks, echo)
    with bar.shown():
        for target, sweep in zip(plan.targets, plan.sweeps):
            folder = out_dir / target.folder
            bar.describe(target.label)
            watch = _Watch(folder, lambda task, t=target: bar.ended(t, task))
            try:
                done = run_sweep(sweep, folder, workers=workers, resume=True, progress=False, echo=lambda _: None,
                                 stop=watch, graph="none", in_process=workers == 1, label=target.label)
            except SweepFailed as exc:  # the other experiments go on; no claims from part of the runs
                watch.read()
                failed.append(f"{target.label}: {exc.message}")
                continue
            except SweepInterrupted as exc:  # Ctrl-C: the finished logs are kept, no claims are written
                raise SweepInterrupted(f"verify-thesis interrupted at {target.label}: {exc.message.removeprefix('sweep interrupted: ')}",
                                       hint=f"finish it with the same options and --resume -o {out_dir}") from None
            watch.read()  # the last manifest, in case its rewrite fell in the same clock tick as the one before
            result.recorded += done.recorded
            result.reused += done.reused
            bar.describe(f"{target.label}: judging {len(sweep.tasks)} log(s)")
            row = judge(target, sweep, folder, out_dir)
            rows.append(row)
            bar.line(row_line(row, min_share))
    if failed:
        raise SweepFailed(f"{len(failed)} experiment(s) have runs that failed, so no claims were written: {failed[0]}"
                          + (" …" if len(failed) > 1 else ""),
                          hint=f"the errors are in each folder's sweep.json; fix and rerun with --resume -o {out_dir}")
    claims = Claims(rows=tuple(rows), seeds=plan.seeds, min_share=min_share, tutor=TUTOR, versions=current_versions())
    for name, data in outputs(claims).items():
        mf.write_atomic(out_dir / name, data)
    result.claims = claims
    result.files = [out_dir / CLAIMS_JSON, out_dir / CLAIMS_MD]
    result.wall_seconds = time.perf_counter() - start
    return result
