"""``mhbp sweep``: every task of a plan on Ray, logs into one folder, ``sweep.json`` kept current.

Order of work: claim the folder (:func:`mhbp.outputs.claim_folder`: created if missing — its
parent must exist, the rule of every ``-o`` — and locked for the whole sweep, so a second sweep
into it at once, ``--resume`` or not, is refused in one line instead of rewriting the manifest
under the first), check it (and, with ``resume``, keep every log that is complete and has the
task's header), write ``sweep.json`` with every task pending, start Ray (at most one worker per
CPU of this machine: more is capped, with a note), keep at most one task per CPU in flight, and as
each task ends write its log (temporary file + rename) and the manifest. A failing task is one
line and the others go on. Ctrl-C stops submitting, cancels the running tasks (their logs become
``.partial``), writes the manifest and shuts Ray down.

With ``graph="none"`` (``mhbp sweep --graph none``, and the learning benchmark) no task opens
Neo4j: the workers need no server, on this machine or on any machine of a cluster.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mhbp.errors import MhbpError
from mhbp.outputs import claim_folder
from mhbp.sweep.interrupt import sigint_flag
from mhbp.sweep import manifest as mf
from mhbp.sweep.execute import InProcessRunner, RayInfo, SweepError, TaskRunner, in_process_session, ray_session
from mhbp.sweep.tasks import SweepPlan
from mhbp.sweep.worker import TaskOutcome, TaskSpec
from recorders.versions import current_versions


class SweepFailed(MhbpError):
    """Some tasks of a sweep failed (the others completed)."""

    exit_code = 1


class SweepInterrupted(MhbpError):
    """The sweep was stopped with Ctrl-C; finished logs are complete, ``--resume`` goes on."""

    exit_code = 130


@dataclass
class SweepResult:
    out_dir: Path
    manifest: dict[str, Any]
    ray: RayInfo | None
    wall_seconds: float
    recorded: list[str] = field(default_factory=list)
    """Run ids recorded by this invocation, in the order they finished."""
    reused: list[str] = field(default_factory=list)
    """Run ids whose complete log was already in the folder (``--resume``)."""
    failed: list[tuple[str, str]] = field(default_factory=list)
    """``(run id, error)`` of every failed task."""
    interrupted: bool = False

    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for task in self.manifest["tasks"]:
            out[task["status"]] = out.get(task["status"], 0) + 1
        return out


def local_cpus() -> int:
    """CPUs this process may run on (its affinity mask, e.g. a container's share; else the machine's)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def specs_for(plan: SweepPlan, indices: Sequence[int], graph: str = "live") -> list[TaskSpec]:
    """The worker specs of the plan's tasks at ``indices`` (``graph``: when each builds its Neo4j graph)."""
    versions = current_versions()
    return [
        TaskSpec(index=t.index, run_id=t.run_id, seed=t.seed, config=t.config.to_dict(), versions=versions, graph=graph)
        for t in (plan.tasks[i] for i in indices)
    ]


class _Progress:
    """The bar over tasks (done / running / failed, ETA) on stderr, or nothing."""

    def __init__(self, enabled: bool, total: int, echo: Callable[[str], None], label: str = "sweep") -> None:
        self._echo = echo
        self._bar = None
        if enabled:
            # deferred: rich only when a progress bar is asked for
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            self._bar = Progress(
                TextColumn(f"[bold]{label}"), BarColumn(), MofNCompleteColumn(),
                TextColumn("done {task.fields[done]} · running {task.fields[running]} · failed {task.fields[failed]}"),
                TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                console=Console(stderr=True), transient=False,
            )
            self._task = self._bar.add_task("sweep", total=total, done=0, running=0, failed=0)

    def __enter__(self) -> _Progress:
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()

    def update(self, *, finished: int, done: int, running: int, failed: int) -> None:
        if self._bar is not None:
            self._bar.update(self._task, completed=finished, done=done, running=running, failed=failed)

    def line(self, text: str) -> None:
        if self._bar is not None:
            self._bar.console.print(text, markup=False, highlight=False)
        else:
            self._echo(text)


def run_sweep(
    plan: SweepPlan,
    out_dir: Path,
    *,
    workers: int = 1,
    address: str | None = None,
    resume: bool = False,
    progress: bool = True,
    echo: Callable[[str], None] = print,
    order: Sequence[int] | None = None,
    stop: Callable[[], bool] | None = None,
    graph: str = "live",
    in_process: bool = False,
    label: str = "sweep",
    folder_claimed: bool = False,
) -> SweepResult:
    """Run ``plan`` into ``out_dir``; see the module docstring.

    ``order`` submits the tasks in another order (their logs do not depend on it); ``stop`` is
    polled like Ctrl-C (tests use it to interrupt a sweep). ``graph`` is each task's
    ``mhbp record --graph`` (the logs are the same whichever). ``in_process`` runs the tasks one
    after another in this process instead of on Ray (``workers`` must be 1; same logs);
    ``label`` names the progress bar and its messages; ``folder_claimed`` says the caller holds the
    folder's claim already (the learning benchmark, for the whole of its run). Raises :class:`SweepFailed` when a task failed and
    :class:`SweepInterrupted` when stopped, after the manifest is written."""
    wall0 = time.perf_counter()
    out_dir = Path(out_dir)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise SweepError(f"--workers {workers!r} must be a whole number >= 1")
    if in_process and (workers != 1 or address is not None):
        raise SweepError(f"in-process tasks run one at a time here: --workers {workers}{' and --address' if address else ''} cannot apply",
                         hint="use --workers 1 without --address, or let Ray run them")
    if address is None and not in_process and workers > local_cpus():
        echo(f"note: --workers {workers} is more than the {local_cpus()} CPU(s) of this machine; using {local_cpus()}")
        workers = local_cpus()
    with nullcontext() if folder_claimed else claim_folder(out_dir, SweepError, what=label):
        return _run_claimed(plan, out_dir, workers=workers, address=address, resume=resume, progress=progress,
                            echo=echo, order=order, stop=stop, graph=graph, in_process=in_process, label=label, wall0=wall0)


def _run_claimed(
    plan: SweepPlan, out_dir: Path, *, workers: int, address: str | None, resume: bool, progress: bool,
    echo: Callable[[str], None], order: Sequence[int] | None, stop: Callable[[], bool] | None, graph: str,
    in_process: bool, label: str, wall0: float,
) -> SweepResult:
    """:func:`run_sweep` with the folder claimed."""
    mf.check_folder(out_dir, plan, resume)
    doc = mf.new_manifest(plan, workers=workers, address=address)
    entries = doc["tasks"]
    result = SweepResult(out_dir=out_dir, manifest=doc, ray=None, wall_seconds=0.0)
    todo: list[int] = []
    for task, entry in zip(plan.tasks, entries):
        path = mf.log_path(out_dir, task.run_id)
        if resume and mf.reusable(path, mf.expected_header(plan, task)) is None:
            entry.update(status="done", sha256=mf.file_sha256(path), reused=True)
            result.reused.append(task.run_id)
        else:
            todo.append(task.index)
    if order is not None:
        rank = {index: i for i, index in enumerate(order)}
        todo.sort(key=lambda i: rank.get(i, len(rank) + i))
    mf.save(out_dir, doc)
    if result.reused:
        echo(f"resuming: {len(result.reused)} of {len(entries)} task(s) already have a complete log in {out_dir}")
    queue = list(reversed(specs_for(plan, todo, graph)))  # pop() from the end takes them in order

    def finish(outcome: TaskOutcome, bar: _Progress) -> None:
        entry = entries[outcome.index]
        entry.update(status=outcome.status, wall_seconds=round(outcome.wall_seconds, 3),
                     sim_seconds=outcome.sim_seconds or None, error=outcome.error or None, host=outcome.host)
        final, partial = mf.log_path(out_dir, outcome.run_id), mf.partial_log_path(out_dir, outcome.run_id)
        if outcome.status == "done" and outcome.log is not None:
            mf.write_atomic(final, outcome.log)
            partial.unlink(missing_ok=True)
            entry["sha256"] = outcome.sha256
            result.recorded.append(outcome.run_id)
        else:
            if outcome.status == "done":  # a worker that sent no bytes
                entry.update(status="failed", error="the worker returned no log")
            if outcome.log is not None:
                mf.write_atomic(partial, outcome.log)
            entry["sha256"] = None
            if entry["status"] == "failed":
                result.failed.append((outcome.run_id, entry["error"]))
                bar.line(f"failed {outcome.run_id}: {entry['error']}")
        mf.save(out_dir, doc)

    def show(bar: _Progress, runner: TaskRunner | InProcessRunner | None) -> None:
        statuses = [e["status"] for e in entries]
        done, failed = statuses.count("done"), statuses.count("failed")
        bar.update(finished=len(entries) - statuses.count("pending"), done=done,
                   running=len(runner.in_flight) if runner else 0, failed=failed)

    if queue:
        session = in_process_session() if in_process else ray_session(workers, address)
        with sigint_flag() as interrupted, session as info:
            result.ray = info
            if in_process:
                echo(f"in this process, one at a time: {len(queue)} task(s) to record into {out_dir}")
            else:
                echo(f"ray: {info.address}, {info.cpus} CPU(s) for tasks (started in {info.start_seconds:.1f} s); "
                     f"{len(queue)} task(s) to record into {out_dir}")
            runner: TaskRunner | InProcessRunner = InProcessRunner() if in_process else TaskRunner(info.cpus)
            checks = [interrupted, *([stop] if stop is not None else []), *([lambda: runner.stopped] if in_process else [])]

            def stopping() -> bool:
                return any(check() for check in checks)

            with _Progress(progress, len(entries), echo, label) as bar:
                show(bar, runner)
                try:
                    while (queue and not stopping()) or runner.in_flight:
                        if stopping():
                            break
                        while queue and runner.has_room():
                            spec = queue.pop()
                            entries[spec.index]["status"] = "running"
                            runner.submit(spec)
                        show(bar, runner)
                        for outcome in runner.wait(0.25):
                            finish(outcome, bar)
                        show(bar, runner)
                    if stopping():
                        result.interrupted = True
                        bar.line("stopping: cancelling the running task(s); finished logs are kept")
                        runner.cancel_all()
                        for outcome in runner.drain(timeout=30.0):
                            finish(outcome, bar)
                except KeyboardInterrupt:  # a second Ctrl-C: kill the workers now
                    result.interrupted = True
                    runner.cancel_all(force=True)
                    for outcome in runner.drain(timeout=5.0):
                        finish(outcome, bar)
                for entry in entries:
                    if entry["status"] in ("pending", "running"):
                        entry["status"] = "pending"
                mf.save(out_dir, doc)
                show(bar, runner)
    result.wall_seconds = time.perf_counter() - wall0
    counts = result.counts()
    summary = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    echo(f"sweep: {len(entries)} task(s) in {result.wall_seconds:.1f} s wall: {summary}"
         + (f" ({len(result.reused)} kept from an earlier run)" if result.reused else ""))
    if result.interrupted:
        raise SweepInterrupted(f"{label} interrupted: {summary}", hint=f"finish it with --resume -o {out_dir}")
    if result.failed:
        names = ", ".join(run_id for run_id, _ in result.failed[:5]) + (" …" if len(result.failed) > 5 else "")
        raise SweepFailed(f"{len(result.failed)} of {len(entries)} task(s) failed: {names}",
                          hint=f"errors are in {out_dir / mf.MANIFEST}; fix and rerun with --resume")
    return result
