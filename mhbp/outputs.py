"""The one rule for the files and folders a command writes (``-o``): a run claims its output path
for the whole of the run, and nothing that is already there is destroyed by accident.

Used by ``mhbp record`` (the log), ``mhbp render`` (the video), ``mhbp export foxglove`` (the
MCAP) through :func:`claim_output`, and by ``mhbp sweep`` / ``mhbp benchmark`` (the folder)
through :func:`claim_folder`. The rule, in the order it is checked:

1. **The parent folder must exist**; it is never created (``mkdir`` without ``-p``): a typo in a
   path is refused, not turned into a tree of folders. A sweep's folder itself is created.
2. **A symlink is resolved**: the claim is on the file it points at, which must pass the same
   checks; the link itself is never replaced by a file. A link that points nowhere is refused
   (writing through it would create a file wherever it points).
3. **Anything that is not a regular file is refused** — a directory, a FIFO, a socket, a
   character or block device — in one line, and left untouched (``-o /dev/null`` never replaces
   ``/dev/null``).
4. **An existing file is refused unless ``force``** (``--force``), which replaces it only when the
   run ends cleanly (a run that fails leaves it as it was).
5. **The claim**: the run's temporary file (``LOG.partial`` for a log, the hidden ``.NAME.partial``
   for a video or an export) is created exclusively — made and locked under a private name, then
   hard-linked into place, so it never exists unlocked — and an exclusive ``fcntl.flock`` on it is
   held until the run ends. A second run into the same ``-o`` finds it locked and is refused in
   one line; the first one's output is exactly a solo run's. The temporary file becomes the output
   by one rename (:meth:`OutputClaim.commit`), under the lock.
6. **A stale temporary file** (one nobody holds the lock of: a recorder killed with SIGKILL, a
   machine that lost power) is never destroyed silently. For a log it holds every flushed event,
   so the recording is refused with one line naming it: recover it with ``mhbp log recover
   LOG.partial OUT``, delete it, or pass ``--force`` (which records over it). A video's or an
   export's temporary file holds nothing worth keeping and is taken over (``stale="replace"``).

The lock is advisory and local (``flock``): it keeps two mHBP runs on one machine (or one
filesystem with working ``flock``) apart; it does not stop other programs. Two runs that could
write the same Neo4j graph are kept apart by the graph's own lease (:mod:`mhbp.run.lease`).
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import secrets
import stat
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from mhbp.errors import MhbpError, OutputError
from mhbp.paths import special_kind

__all__ = ["FolderClaim", "OutputClaim", "check_parent", "claim_folder", "claim_output", "hidden_partial", "log_partial"]


def is_disk_full(exc: BaseException) -> bool:
    """True for a full disk or an exceeded quota, raised as ``OSError`` or as a library's error
    that quotes the OS's (polars' ``ComputeError: … No space left on device (os error 28)``)."""
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return True
    text = str(exc)
    return isinstance(exc, Exception) and ("No space left on device" in text or "Disk quota exceeded" in text)


def disk_full(path: Path) -> OutputError:
    """The one-line error of a write into ``path`` that a full disk stopped."""
    return OutputError(f"the disk is full: cannot write {path} (no space left on device); no partial file is left "
                       "and what was there before is unchanged", hint="free some space and run the command again")


def log_partial(out: Path) -> Path:
    """Where a log is written until its run ends cleanly: ``LOG.partial`` (readable, recoverable)."""
    return out.with_name(out.name + ".partial")


def hidden_partial(out: Path) -> Path:
    """Where a video or an export is written until it is complete: the hidden ``.NAME.partial``."""
    return out.with_name(f".{out.name}.partial")


def check_parent(path: Path, error: type[MhbpError] = MhbpError, *, option: str = "output") -> None:
    """The folder ``path`` goes into exists (rule 1: it is never created)."""
    parent = path.parent
    if not parent.is_dir():
        what = "is not a folder" if parent.exists() else "does not exist"
        raise error(f"{option} folder {parent} {what}", hint="create it or choose another -o")


def resolve(out: Path, error: type[MhbpError] = MhbpError, *, example: str = "run.mcap") -> Path:
    """The file a claim on ``out`` writes: ``out`` itself, or the file its symlink points at
    (rules 1–3). Raises ``error`` for a missing parent folder, a dangling link or a special file."""
    out = Path(out)
    target = out
    if out.is_symlink():
        target = Path(os.path.realpath(out))
        if not target.exists():
            raise error(f"output {out} is a symlink to {target}, which does not exist: refusing to write through it",
                        hint="give the path of a file itself, or remove the link")
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise error(f"output {out} cannot be examined: {exc.strerror or exc}", hint="choose another -o") from None
    if mode is not None:
        kind = special_kind(mode)
        if kind is not None:
            via = f" (a symlink to {target})" if target != out else ""
            if stat.S_ISDIR(mode):
                raise error(f"output {out}{via} is a directory", hint=f"give a file name, e.g. -o {example}")
            raise error(f"output {out}{via} is {kind}, not a regular file: refusing to replace it",
                        hint=f"give the name of a new or regular file, e.g. -o {example}")
    check_parent(target, error)
    return target


@dataclass
class OutputClaim:
    """A run's hold on its output (see the module doc): write :attr:`partial`, then :meth:`commit`.

    A context manager: leaving it releases the lock; the temporary file is removed unless it was
    committed or :attr:`keep` is set (a log that started: a crash keeps the readable partial)."""

    out: Path
    """The output as given (``-o``)."""
    path: Path
    """The file that is written (``out``, or the file its symlink points at)."""
    partial: Path
    fd: int
    keep: bool = False
    """Leave the temporary file on release (set once a log has started)."""
    force: bool = False
    error: type[MhbpError] = MhbpError
    committed: bool = field(default=False, init=False)

    def commit(self) -> Path:
        """Rename the finished temporary file over :attr:`path` (the lock is still held).

        What appeared at :attr:`path` during the run is checked again: a special file, or a file
        when not :attr:`force`, is not replaced — the finished output stays under :attr:`partial`
        (kept) and ``error`` says so in one line."""
        try:
            mode = os.stat(self.path).st_mode
        except FileNotFoundError:
            mode = None
        if mode is not None and (special_kind(mode) is not None or not self.force):
            self.keep = True
            what = special_kind(mode) or "a file"
            raise self.error(f"{what} appeared at {self.path} during the run: it is left as it is, and the finished "
                             f"output is kept as {self.partial}", hint=f"move {self.partial} where you want it")
        os.replace(self.partial, self.path)
        self.committed = True
        return self.path

    def release(self) -> None:
        """Drop the lock; remove the temporary file unless committed or :attr:`keep`. Idempotent."""
        if self.fd < 0:
            return
        try:
            if not self.committed and not self.keep:
                with contextlib.suppress(FileNotFoundError):
                    if _same_file(self.fd, self.partial):
                        self.partial.unlink()
        finally:
            os.close(self.fd)
            self.fd = -1

    def __enter__(self) -> OutputClaim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _same_file(fd: int, path: Path) -> bool:
    """Whether ``path`` still names the file open as ``fd``."""
    try:
        here, there = os.fstat(fd), os.stat(path)
    except FileNotFoundError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _create_locked(partial: Path) -> int | None:
    """``partial`` created and locked in one step (made under a private name, locked, then
    hard-linked into place); its descriptor, or None when ``partial`` already exists."""
    private = partial.with_name(f".{partial.name}.claim-{os.getpid()}-{secrets.token_hex(4)}")
    fd = os.open(private, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666 & ~_umask())
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # a new file: nobody else can hold it
        try:
            os.link(private, partial)
        except FileExistsError:
            os.close(fd)
            return None
        except OSError as exc:
            if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
                raise
            os.close(fd)  # a filesystem without hard links: an exclusive create, then the lock
            try:
                fd = os.open(partial, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666 & ~_umask())
            except FileExistsError:
                return None
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return fd
    except BaseException:
        with contextlib.suppress(OSError):
            os.close(fd)
        raise
    finally:
        private.unlink(missing_ok=True)


def _take_stale(partial: Path) -> int | None:
    """The lock of an existing ``partial`` nobody holds (its descriptor), None when it vanished
    meanwhile; raises ``BlockingIOError`` when a live run holds it."""
    try:
        fd = os.open(partial, os.O_RDWR | os.O_CLOEXEC | os.O_NOFOLLOW)
    except FileNotFoundError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        if not _same_file(fd, partial):  # renamed or replaced while we looked: look again
            os.close(fd)
            return None
        return fd
    except BaseException:
        os.close(fd)
        raise


def claim_output(
    out: Path,
    *,
    force: bool = False,
    partial_of: Callable[[Path], Path] = log_partial,
    stale: str = "refuse",
    error: type[MhbpError] = MhbpError,
    example: str = "run.mcap",
    stale_hint: Callable[[Path, Path], str] | None = None,
) -> OutputClaim:
    """Claim ``out`` for a run (the module doc's rules); raises ``error`` with one line when it
    cannot be had. ``partial_of`` names the temporary file; ``stale`` is ``refuse`` (a log's
    partial: refused unless ``force``) or ``replace`` (taken over); ``stale_hint`` words the way
    out of a refused stale file (``(partial, out) -> hint``)."""
    if stale not in ("refuse", "replace"):
        raise ValueError(f"stale must be 'refuse' or 'replace', not {stale!r}")
    out = Path(out)
    path = resolve(out, error, example=example)
    if path.exists() and not force:
        via = f" (a symlink to {path})" if path != out else ""
        raise error(f"output {out}{via} already exists", hint="add --force to replace it when the run ends, or choose another -o")
    partial = partial_of(path)
    if partial.is_symlink() or (partial.exists() and not partial.is_file()):
        raise error(f"{partial}, the temporary file of output {out}, is in the way (not a regular file)",
                    hint="remove it or choose another -o")
    for _ in range(5):
        try:
            fd = _create_locked(partial)
            if fd is None:
                fd = _take_stale(partial)
                if fd is None:
                    continue
                if stale == "refuse" and not force:
                    os.close(fd)
                    hint = stale_hint(partial, out) if stale_hint is not None else "delete it, or add --force to write over it"
                    raise error(f"{partial} is left from an earlier run into {out} that did not finish", hint=hint)
                os.ftruncate(fd, 0)  # ours now: start it afresh, under the lock
        except BlockingIOError:
            raise error(f"output {out} is being written by another run right now (it holds {partial})",
                        hint="wait for that run to end, or choose another -o") from None
        except OSError as exc:
            raise error(f"cannot claim output {out}: {exc.strerror or exc}", hint="choose another -o") from None
        return OutputClaim(out=out, path=path, partial=partial, fd=fd, force=force, error=error)
    raise error(f"output {out}: its temporary file {partial} keeps changing under another run", hint="try again")


@dataclass
class FolderClaim:
    """A run's hold on its output folder (``flock`` on the folder itself; nothing is written for it)."""

    path: Path
    fd: int

    def release(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1

    def __enter__(self) -> FolderClaim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def claim_folder(folder: Path, error: type[MhbpError] = MhbpError, *, what: str = "run") -> FolderClaim:
    """Create ``folder`` if missing (its parent must exist, rule 1) and lock it for the whole run: a
    second run into the same folder at once is refused in one line (it would rewrite the first
    one's manifest under it)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise error(f"-o {folder} is a file, not a folder", hint=f"give a folder for the {what}'s logs")
    if not folder.exists():
        check_parent(folder, error, option="-o")
        try:
            folder.mkdir(exist_ok=True)
        except OSError as exc:
            raise error(f"cannot create the folder {folder}: {exc.strerror or exc}", hint="choose another -o") from None
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise error(f"{folder} is in use by another {what} running right now",
                    hint=f"wait for it to end (then --resume finishes what is left), or give another -o") from None
    return FolderClaim(folder, fd)
