"""What ``mhbp benchmark learning`` will run: tiers, agents × seeds as sweep tasks, the output folder rule.

Everything here runs before any recording starts, so an unknown task or agent, a bad seed list,
a run shorter than one episode or an output folder in the way stops the benchmark with one line
and nothing written.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mhbp.benchmark.agents import AGENTS, benchmark_config
from mhbp.body import load_body
from mhbp.errors import ConfigError, LogError, RegistryError, did_you_mean
from mhbp.run.header import run_id_for
from mhbp.sweep import manifest as mf
from mhbp.sweep.tasks import SweepPlan, SweepTask, parse_seeds

AGENT_KEY = "agent"
"""The sweep ``set`` key that names a task's agent in ``sweep.json``."""
OUTPUTS = ("summary.json", "summary.md", "curves.png")
MAX_MINUTES = 1440
TARGET_PREFIX = "benchmark learning "
"""How ``sweep.json``'s ``target`` starts in a benchmark's folder (``--force`` clears only those)."""


@dataclass(frozen=True)
class Tier:
    """Default seeds and length of a tier (``--seeds`` and ``--minutes`` override them)."""

    seeds: str
    minutes: float
    about: str


TIERS = {
    "smoke": Tier("0-2", 3.0, "3 seeds × 3 simulated minutes: does every agent run and score (minutes of CPU)"),
    "full": Tier("0-9", 30.0, "10 seeds × 30 simulated minutes: the figures of LEARNING.md (hours of CPU)"),
}


@dataclass(frozen=True)
class BenchmarkPlan:
    task: str
    agents: tuple[str, ...]
    seeds: tuple[int, ...]
    minutes: float
    tier: str
    sweep: SweepPlan

    @property
    def tier_overridden(self) -> bool:
        """Whether ``--seeds`` or ``--minutes`` replaced the tier's own values."""
        tier = TIERS[self.tier]
        return list(self.seeds) != parse_seeds(tier.seeds) or self.minutes != tier.minutes

    def agent_of(self, task: SweepTask) -> str:
        return dict(task.sets)[AGENT_KEY]


def parse_agents(text: str) -> tuple[str, ...]:
    """``"graph,thesis"`` → the agent names in order; an unknown or repeated name is one line."""
    names = tuple(part.strip() for part in str(text).split(",") if part.strip())
    if not names:
        raise ConfigError(f"--agents {text!r} names no agent", hint=f"e.g. --agents {','.join(list(AGENTS)[:2])}")
    for name in names:
        if name not in AGENTS:
            raise RegistryError(f"--agents: unknown agent {name!r}{did_you_mean(name, list(AGENTS))}",
                                hint=f"known agents: {', '.join(AGENTS)}")
    twice = next((n for n in names if names.count(n) > 1), None)
    if twice is not None:
        raise ConfigError(f"--agents {text!r}: {twice!r} is listed twice (its runs would be the same)")
    return names


def check_minutes(minutes: float, episode_seconds: float) -> float:
    """``minutes`` as a float if a run that long scores at least one episode, else one line."""
    if isinstance(minutes, bool) or not isinstance(minutes, int | float) or not math.isfinite(minutes) or minutes <= 0:
        raise ConfigError(f"--minutes {minutes!r} must be a positive number of simulated minutes", hint="e.g. --minutes 30")
    if minutes > MAX_MINUTES:
        raise ConfigError(f"--minutes {minutes:g}: at most {MAX_MINUTES} simulated minutes (a day) per run", hint="split it, or use mhbp record")
    if minutes * 60.0 < episode_seconds:
        raise ConfigError(f"--minutes {minutes:g} is shorter than one episode ({episode_seconds:g} simulated s): nothing would be scored",
                          hint=f"give at least --minutes {episode_seconds / 60.0:.2g}")
    return float(minutes)


def plan_benchmark(task: str, agents: Sequence[str], seeds: str | None = None, minutes: float | None = None,
                   tier: str = "full") -> BenchmarkPlan:
    """Resolve every (seed, agent) run: its config (:func:`benchmark_config`) and run id; seeds outermost,
    so an interrupted benchmark has every agent on its first seeds."""
    if tier not in TIERS:
        raise ConfigError(f"--tier {tier!r} is not a tier{did_you_mean(tier, list(TIERS))}", hint=f"one of {', '.join(TIERS)}")
    if not agents:
        raise ConfigError("--agents names no agent", hint=f"e.g. --agents {','.join(list(AGENTS)[:2])}")
    seed_list = parse_seeds(seeds if seeds is not None else TIERS[tier].seeds)
    minutes = TIERS[tier].minutes if minutes is None else minutes
    configs = {name: benchmark_config(task, name, 1.0) for name in agents}  # names checked before the length
    first = next(iter(configs.values()))
    minutes = check_minutes(minutes, first.task.episode_seconds)
    configs = {name: benchmark_config(task, name, minutes) for name in agents}
    body = load_body(first.body.path)
    tasks: list[SweepTask] = []
    for seed in seed_list:
        for name, config in configs.items():
            tasks.append(SweepTask(index=len(tasks), seed=seed, sets=((AGENT_KEY, name),), config=config,
                                   run_id=run_id_for(config, seed, body.sha256)))
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):
        dup = next(t for t in tasks if ids.count(t.run_id) > 1)
        raise ConfigError(f"two agents would record the same run ({dup.run_id}, {dup.label()}): their presets are equal")
    sweep = SweepPlan(target=f"{TARGET_PREFIX}{task}", base=configs[agents[0]], body_name=body.name,
                      body_sha256=body.sha256, tasks=tuple(tasks), set_keys=(AGENT_KEY,))
    return BenchmarkPlan(task=task, agents=tuple(agents), seeds=tuple(seed_list), minutes=minutes, tier=tier, sweep=sweep)


def check_folder(out_dir: Path, *, resume: bool, force: bool) -> None:
    """Refuse a non-empty ``out_dir`` unless ``resume`` (keep its finished logs) or ``force`` (start
    afresh: :func:`clear_folder` deletes the files of an earlier benchmark there, nothing else)."""
    if resume and force:
        raise ConfigError("--resume and --force contradict each other", hint="--resume keeps finished logs, --force records everything again")
    if out_dir.exists() and not out_dir.is_dir():
        raise LogError(f"-o {out_dir} is a file, not a folder", hint="give a folder for the benchmark's logs")
    if not out_dir.exists() or resume:
        return
    entries = sorted(p.name for p in out_dir.iterdir())
    if not entries:
        return
    if not force:
        shown = ", ".join(entries[:3]) + (" …" if len(entries) > 3 else "")
        raise LogError(f"-o {out_dir} is not empty ({len(entries)} entries: {shown})",
                       hint="add --resume to keep its finished logs and record the rest, --force to record everything again, or give another folder")
    if (out_dir / mf.MANIFEST).is_file():
        target = str(mf.load(out_dir).get("target", ""))
        if not target.startswith(TARGET_PREFIX):
            raise LogError(f"-o {out_dir} holds a sweep ({target or 'no target'}), not a learning benchmark: --force deletes only a benchmark's files",
                           hint="give another folder")


def clear_folder(out_dir: Path) -> None:
    """``--force``: delete an earlier benchmark's files in ``out_dir`` (:func:`earlier_benchmark_files`)."""
    if out_dir.is_dir():
        for path in earlier_benchmark_files(out_dir):
            path.unlink(missing_ok=True)


def earlier_benchmark_files(out_dir: Path) -> list[Path]:
    """The logs ``sweep.json`` lists (and their partials), ``sweep.json`` itself and the three outputs."""
    files = [out_dir / name for name in OUTPUTS]
    if (out_dir / mf.MANIFEST).is_file():
        doc = mf.load(out_dir)
        for entry in doc["tasks"]:
            run_id = str(entry.get("run_id", ""))
            if run_id and "/" not in run_id and run_id not in (".", ".."):
                files += [mf.log_path(out_dir, run_id), mf.partial_log_path(out_dir, run_id)]
        files.append(out_dir / mf.MANIFEST)
    return files
