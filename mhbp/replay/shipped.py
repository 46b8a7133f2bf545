"""The shipped logs ``data/logs/<experiment>.mcap``: which runs they are, and re-recording them.

Every shipped log is the experiment's config with the scripted tutor, seed :data:`SEED` and the
simulated length in :data:`SHIPPED` (``run.sim_seconds`` overridden). The lengths are long
enough for each experiment's thesis claim (``mhbp/report/thesis_claims.py``) to hold not only
on the shipped seed but on at least 4 of seeds 1-5 where the engines allow it
(``bench/thesis_seeds.py`` records them; figures in BENCHMARKS.md), and short enough that the
twelve logs stay at a few MB and replay in a few minutes on a 2-core machine.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from mhbp.errors import ConfigError, did_you_mean
from mhbp.graphdb.connect import driver_or_open
from mhbp.paths import DATA_DIR, LOGS_DIR
from mhbp.run.record import record, resolve_config
from projections.fingerprint import graph_drop, graph_fingerprint, graph_stats
from recorders.reader import open_log

SEED = 1
"""The seed of every shipped log."""

SHIPPED: dict[str, float] = {
    # one simulated minute: 40-60 Decision cycles, enough for each claim on seeds 1-5
    "baseline": 60.0,
    "experiment-01": 60.0,
    "experiment-02": 60.0,
    "experiment-03": 60.0,
    "experiment-04": 60.0,
    "experiment-05": 60.0,
    "experiment-06": 60.0,
    "experiment-07": 60.0,
    "experiment-08": 60.0,
    "experiment-09": 60.0,
    "experiment-10": 60.0,
    # the tutor rewards only when exploration has brought the hand over the head: ten minutes, in
    # which seeds 1-4 get there (bench/thesis_seeds.py); the thesis ran three hours (see
    # data/golden/thesis-scale/)
    "experiment-11": 600.0,
}
"""Experiment → simulated seconds of its shipped log."""


def shipped_path(name: str, out_dir: Path | None = None) -> Path:
    return (out_dir if out_dir is not None else LOGS_DIR) / f"{name}.mcap"


def golden_path(name: str, out_dir: Path | None = None) -> Path:
    """``data/golden/<experiment>.json``: the expected dump paired with a shipped log."""
    return (out_dir if out_dir is not None else DATA_DIR / "golden") / f"{name}.json"


def golden_record(driver: Any, database: str, run_id: str, log: Path) -> dict[str, Any]:
    """What a shipped log must project to: its bytes' hash, event count, graph fingerprint and counts."""
    labels, types = graph_stats(driver, database, run_id)
    return {
        "log": log.name,
        "log_sha256": hashlib.sha256(log.read_bytes()).hexdigest(),
        "events": open_log(log).status().count,
        "graph_fingerprint": graph_fingerprint(driver, database, run_id),
        "nodes": dict(sorted(labels.items())),
        "relationships": dict(sorted(types.items())),
    }


def write_golden(record: dict[str, Any], path: Path) -> None:
    """Write a golden record as stable, sorted JSON (temp file, then rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(record, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    tmp.replace(path)


def select(only: list[str] | None) -> list[str]:
    """The shipped experiments to record, in table order; an unknown name is a ConfigError."""
    if not only:
        return list(SHIPPED)
    for name in only:
        if name not in SHIPPED:
            raise ConfigError(
                f"--only {name!r} is not a shipped experiment{did_you_mean(name, list(SHIPPED))}",
                hint="one of " + ", ".join(SHIPPED),
            )
    return [name for name in SHIPPED if name in only]


def ship(
    *,
    only: list[str] | None = None,
    out_dir: Path | None = None,
    driver: Any = None,
    database: str | None = None,
    echo: Callable[[str], None] | None = None,
) -> Iterator[str]:
    """Record the selected shipped logs; yields one line per log. The live graph of each
    recording is dropped afterwards (the shipped logs are the record, not the shared database)."""
    names = select(only)
    if out_dir is not None and not Path(out_dir).is_dir():
        raise ConfigError(f"--out-dir {out_dir} is not a folder", hint="create it first")

    driver, database, own = driver_or_open(driver, database)
    try:
        for name in names:
            if echo is not None:
                echo(f"recording {name} ({SHIPPED[name]:g} s simulated, seed {SEED}) …")
            config = resolve_config(name, sim_seconds=SHIPPED[name], tutor="scripted")
            out = shipped_path(name, out_dir)
            result = record(config, SEED, out=out, driver=driver, database=database, handle_sigint=False, force=True)
            golden = golden_record(driver, database, result.header.run_id, out)
            write_golden(golden, golden_path(name, out_dir))
            graph_drop(driver, database, result.header.run_id)
            s = result.stats
            yield (
                f"{name:14s} {out}  {out.stat().st_size / 1024:7.1f} KiB  {s.events} events  "
                f"{s.cycles} cycles ({s.decisions_taken} decided)  {result.wall_seconds:.1f} s wall"
            )
    finally:
        if own:
            driver.close()
