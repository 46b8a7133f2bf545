"""A sweep's tasks: seeds × the cartesian product of the ``--set`` values, each with its run id.

Everything here runs before any task starts, so a bad seed list, an unknown key or a value of
the wrong type stops the sweep with the config's one-line error and nothing written.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from mhbp.body import load_body
from mhbp.config import overrides
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError
from mhbp.run.header import run_id_for
from mhbp.run.options import MAX_SEED, resolve_config

MAX_TASKS = 100_000

_RANGE = re.compile(r"^(\d+)(?:-(\d+))?$")


def parse_seeds(text: str) -> list[int]:
    """``"0-9"``, ``"3"``, ``"0,2,5-7"`` → the seeds in the order given; duplicates refused."""
    seeds: list[int] = []
    for part in str(text).split(","):
        match = _RANGE.match(part.strip())
        if match is None:
            raise ConfigError(f"--seeds {text!r}: {part.strip()!r} is not a seed or a range", hint="e.g. --seeds 0-9 or --seeds 0,3,5-7")
        first = int(match.group(1))
        last = int(match.group(2)) if match.group(2) is not None else first
        if last < first:
            raise ConfigError(f"--seeds {text!r}: the range {part.strip()} runs backwards", hint=f"write {last}-{first}")
        if last - first + 1 + len(seeds) > MAX_TASKS:
            raise ConfigError(f"--seeds {text!r}: more than {MAX_TASKS} seeds")
        seeds.extend(range(first, last + 1))
    twice = sorted({s for s in seeds if seeds.count(s) > 1}) if len(set(seeds)) != len(seeds) else []
    if twice:
        raise ConfigError(f"--seeds {text!r}: seed {twice[0]} is listed twice (its tasks would be identical)")
    return seeds


@dataclass(frozen=True)
class SweepTask:
    """One run of the sweep."""

    index: int
    """Position in the expansion (seeds outermost, then the ``--set`` values in order)."""
    seed: int
    sets: tuple[tuple[str, Any], ...]
    """This task's ``--set`` values, ``(section.key, value)`` in option order."""
    config: RunConfig
    run_id: str

    def label(self) -> str:
        """``seed 3, decision.max_hops=2`` for people."""
        return ", ".join([f"seed {self.seed}", *(f"{k}={_text(v)}" for k, v in self.sets)])


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return str(value)


@dataclass(frozen=True)
class SweepPlan:
    """What a sweep will run: the base config (overrides applied), its body and every task."""

    target: str
    base: RunConfig
    body_name: str
    body_sha256: str
    tasks: tuple[SweepTask, ...]
    set_keys: tuple[str, ...]


def plan_sweep(
    target: str,
    seeds: Sequence[int],
    sets: Sequence[str] = (),
    *,
    sim_seconds: float | None = None,
    tutor: str | None = None,
    body: str | None = None,
) -> SweepPlan:
    """Resolve ``target`` with the overrides, parse ``--set`` options and expand every task."""
    base = resolve_config(target, sim_seconds=sim_seconds, tutor=tutor, body=body)
    if not seeds:
        raise ConfigError("--seeds names no seed", hint="e.g. --seeds 0-9")
    if any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds):
        raise ConfigError(f"--seeds {list(seeds)!r}: seeds are whole numbers >= 0")
    too_large = [s for s in seeds if s > MAX_SEED]
    if too_large:
        raise ConfigError(f"--seeds: seed {too_large[0]} is too large: a run header holds seeds from 0 to {MAX_SEED} (2**63 - 1)",
                          hint="use smaller seeds")
    parsed = overrides.parse_sets(sets)
    combos = list(itertools.product(*[[(key, v) for v in values] for key, values in parsed]))
    if len(seeds) * len(combos) > MAX_TASKS:
        raise ConfigError(f"the sweep has {len(seeds) * len(combos)} tasks, more than {MAX_TASKS}", hint="split it into smaller sweeps")
    configs = [overrides.apply(base, combo) for combo in combos]
    for combo, config in zip(combos, configs):
        if config.tutor.kind == "human":
            where = f"--set {', '.join(f'{k}={_text(v)}' for k, v in combo)}" if combo else f"{target}: tutor.kind"
            raise ConfigError(f"{where}: a sweep cannot have a human tutor (no one can reward many runs at once)",
                              hint="use --tutor scripted or --tutor none")
    loaded = load_body(base.body.path)
    tasks: list[SweepTask] = []
    for seed in seeds:
        for combo, config in zip(combos, configs):
            run_id = run_id_for(config, seed, loaded.sha256)
            tasks.append(SweepTask(index=len(tasks), seed=seed, sets=tuple(combo), config=config, run_id=run_id))
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):  # a --set value equal to another after coercion (1 and 1.0)
        dup = next(t for t in tasks if ids.count(t.run_id) > 1)
        raise ConfigError(f"two tasks would be the same run ({dup.run_id}: {dup.label()})", hint="give each --set value once")
    return SweepPlan(
        target=target, base=base, body_name=loaded.name, body_sha256=loaded.sha256,
        tasks=tuple(tasks), set_keys=tuple(k for k, _ in parsed),
    )
