"""Where a video or export goes: checked before the re-simulation, so a folder that cannot take the
file is one clear error at once, not a traceback minutes later."""

from __future__ import annotations

import errno
import tempfile
from pathlib import Path

from mhbp.errors import ViewError


def check_target(out: Path, *, example: str) -> Path:
    """``out`` if a file can be written there: not a folder, in a folder that exists and takes a
    new file (``example`` is the ``-o`` the hints suggest, e.g. ``run.mp4``)."""
    out = Path(out)
    if out.is_dir():
        raise ViewError(f"output {out} is a directory", hint=f"give a file name, e.g. -o {out / example}")
    folder = out.parent
    if not folder.is_dir():
        raise ViewError(f"output folder {folder} does not exist", hint="create it or choose another -o")
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=f".{out.name}."):
            pass
    except OSError as exc:
        raise writing_error(out, exc) from None
    return out


def writing_error(out: Path, exc: OSError) -> ViewError:
    """The one-line error for an ``OSError`` met while writing ``out`` (read-only, no permission, full)."""
    folder = Path(out).parent
    reason = {
        errno.EROFS: f"{folder} is on a read-only file system",
        errno.EACCES: f"no permission to write in {folder}",
        errno.EPERM: f"no permission to write in {folder}",
        errno.ENOSPC: f"the disk holding {folder} is full",
        errno.EDQUOT: f"the disk quota for {folder} is used up",
    }.get(exc.errno or 0, f"{exc.strerror or exc} in {folder}")
    hint = "free some space or choose another -o" if exc.errno in (errno.ENOSPC, errno.EDQUOT) else \
        f"choose -o in a folder you can write to, e.g. -o ~/{Path(out).name}"
    return ViewError(f"cannot write {out}: {reason}", hint=hint)
