"""Where recordings announce their tutor socket: one private file per recording.

A recording with ``--tutor human`` writes ``<data_home>/tutor/<run id>.<pid>.json`` (folder 0700,
file 0600) with its port and per-run token, and removes it when it ends; so two recordings never
share a file, and ``mhbp tutor`` picks the one it needs (``--run`` when several listen).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

from mhbp.errors import TutorError
from mhbp.paths import data_home


def tutor_dir() -> Path:
    """The folder of the announce files."""
    return data_home() / "tutor"


def tutor_file(run_id: str, pid: int | None = None) -> Path:
    """The announce file of recording ``run_id`` in process ``pid`` (default: this process)."""
    return tutor_dir() / f"{run_id}.{os.getpid() if pid is None else pid}.json"


def write_private_json(path: Path, payload: dict) -> None:
    """Write ``payload`` to ``path`` in a 0700 folder as a 0600 file, atomically."""
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    os.chmod(path.parent, 0o700)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        json.dump(payload, fh)
    os.replace(tmp, path)


def read_announce(path: Path) -> dict:
    """The announce file's content: ``run_id``, ``port``, ``token`` (and ``pid``); a clear error if unusable."""
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
        int(info["port"]), str(info["token"])
    except FileNotFoundError:
        raise TutorError(
            f"no recording is listening for a tutor ({path} does not exist)",
            hint="start one with 'mhbp record baseline --tutor human'",
        ) from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise TutorError(f"cannot read the tutor file {path}: {exc}", hint="restart the recording") from None
    return info


def _alive(pid: object) -> bool:
    """False only when ``pid`` is a process id that no longer runs (a file without one may be live)."""
    if not isinstance(pid, int) or isinstance(pid, bool):
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    return True


def find_announce(run: str | None = None, warn: Callable[[str], None] | None = None) -> Path:
    """The announce file of the one live recording (of run ``run`` when given); an unreadable file
    (another recording's, damaged) is skipped and named through ``warn``; when only unreadable files
    are there, the first one's error is raised."""
    folder = tutor_dir()
    found: list[tuple[Path, dict]] = []
    damaged: list[TutorError] = []
    for path in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        try:
            info = read_announce(path)
        except TutorError as exc:  # another recording's file, damaged: it must not block this one
            damaged.append(exc)
            continue
        if _alive(info.get("pid")) and (run is None or info.get("run_id") == run):
            found.append((path, info))
    if not found and damaged:
        raise damaged[0]  # the only files there are unreadable: that is the problem to name
    if not found:
        which = f"for run {run!r} " if run is not None else ""
        raise TutorError(
            f"no recording is listening for a tutor {which}(no announce file in {folder})",
            hint="start one with 'mhbp record baseline --tutor human'",
        )
    if len(found) > 1:
        runs = ", ".join(str(info.get("run_id")) for _, info in found)
        raise TutorError(f"{len(found)} recordings are listening for a tutor (runs {runs})", hint="choose one with --run RUN_ID")
    for exc in damaged if warn is not None else ():
        warn(f"warning: skipped {exc.message}")
    return found[0][0]
