"""``DIR/sweep.json`` and the files of a sweep folder, always written through a temporary file.

Layout of a sweep folder::

    sweep.json               the plan and every task: seed, --set values, config diff, run id,
                             log file, its SHA-256, status, wall time
    <run id>.mcap            one complete log per finished task
    <run id>.mcap.partial    what a failed or interrupted task had written (recorded again by --resume)
    tables/                  Parquet tables (``--project``, or ``mhbp report DIR``)
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from types import SimpleNamespace
from typing import Any

from mhbp.config.experiments import config_diff
from mhbp.errors import LogError, MhbpError
from mhbp.outputs import disk_full, is_disk_full
from mhbp.run.header import make_header
from mhbp.sweep.tasks import SweepPlan, SweepTask
from recorders.reader import open_log
from recorders.versions import current_versions

FORMAT = "mhbp-sweep/1"
MANIFEST = "sweep.json"


def log_path(out_dir: Path, run_id: str) -> Path:
    return out_dir / f"{run_id}.mcap"


def partial_log_path(out_dir: Path, run_id: str) -> Path:
    return out_dir / f"{run_id}.mcap.partial"


def write_atomic(path: Path, data: bytes) -> None:
    """``data`` into ``path`` via a temporary file in the same folder, fsync'd, then renamed."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes it user-only; a log is as readable as any file
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if is_disk_full(exc):
            raise disk_full(path) from None
        raise


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _plain(value: Any) -> Any:
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def plan_id(plan: SweepPlan) -> str:
    """A hash of the tasks' run ids in order: two sweeps with the same tasks share it."""
    return hashlib.sha256("\n".join(t.run_id for t in plan.tasks).encode()).hexdigest()[:16]


def expected_header(plan: SweepPlan, task: SweepTask) -> Any:
    """The run header ``mhbp record`` writes for this task (the resume check compares with it)."""
    body = SimpleNamespace(name=plan.body_name, sha256=plan.body_sha256)
    return make_header(task.config, task.seed, body, task.run_id)


def task_entry(plan: SweepPlan, task: SweepTask) -> dict[str, Any]:
    """A task's row in ``sweep.json`` before it ran."""
    return {
        "index": task.index,
        "run_id": task.run_id,
        "seed": task.seed,
        "set": {k: _plain(v) for k, v in task.sets},
        "config_diff": [{"key": k, "base": _plain(a), "task": _plain(b)} for k, a, b in config_diff(plan.base, task.config)],
        "log": log_path(Path("."), task.run_id).name,
        "sha256": None,
        "status": "pending",
        "wall_seconds": None,
        "sim_seconds": None,
        "error": None,
        "host": None,
        "reused": False,
    }


def new_manifest(plan: SweepPlan, *, workers: int, address: str | None) -> dict[str, Any]:
    """The whole ``sweep.json`` document for ``plan``, every task pending."""
    return {
        "format": FORMAT,
        "plan": plan_id(plan),
        "target": plan.target,
        "experiment": plan.base.experiment,
        "seeds": sorted({t.seed for t in plan.tasks}),
        "set_keys": list(plan.set_keys),
        "sim_seconds": plan.base.run.sim_seconds,
        "tutor": plan.base.tutor.kind,
        "body": {"name": plan.body_name, "sha256": plan.body_sha256},
        "versions": current_versions(),
        "workers": workers,
        "address": address or "local",
        "tasks": [task_entry(plan, t) for t in plan.tasks],
    }


def save(out_dir: Path, manifest: dict[str, Any]) -> None:
    write_atomic(out_dir / MANIFEST, (json.dumps(manifest, indent=1, sort_keys=False) + "\n").encode())


def load(out_dir: Path) -> dict[str, Any]:
    """``DIR/sweep.json``, checked to be a sweep manifest."""
    path = out_dir / MANIFEST
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MhbpError(f"{out_dir}: no {MANIFEST}: not a sweep folder", hint="write one with 'mhbp sweep … -o DIR'") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MhbpError(f"{path}: unreadable sweep manifest ({exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or not isinstance(doc.get("tasks"), list):
        raise MhbpError(f"{path}: not an {FORMAT} manifest")
    return doc


def reusable(path: Path, header: Any) -> str | None:
    """None when ``path`` is a complete log of a completed run with exactly ``header``; else why not."""
    if not path.exists():
        return "no log"
    try:
        reader = open_log(path)
    except (MhbpError, OSError) as exc:
        return f"unreadable ({exc})"
    status = reader.status()
    if not status.complete or status.ended != "completed":
        return f"not a completed run ({status.message})"
    if reader.header != header:
        return "another header (config, body or versions changed)"
    return None


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def check_folder(out_dir: Path, plan: SweepPlan, resume: bool) -> dict[str, Any] | None:
    """Refuse an output folder that is a file or holds another sweep; the old manifest on ``--resume``."""
    if out_dir.exists() and not out_dir.is_dir():
        raise MhbpError(f"-o {out_dir} is a file, not a folder", hint="give a folder for the sweep's logs")
    if not out_dir.exists():
        return None
    old = load(out_dir) if (out_dir / MANIFEST).exists() else None
    if old is not None and old.get("plan") != plan_id(plan):
        raise MhbpError(
            f"{out_dir} holds another sweep ({old.get('experiment')}, {len(old['tasks'])} tasks, other run ids)",
            hint="give another -o folder",
        )
    if not resume and (old is not None or any(out_dir.glob("*.mcap"))):
        raise LogError(f"{out_dir} already holds a sweep's logs", hint="add --resume to finish it, or give another -o folder")
    return old
