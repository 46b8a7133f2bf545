"""Neo4j's own bulk importer into a staged store, and the swap of the local server's database for it.

``mhbp project --rebuild`` replaces the local server's ``neo4j`` database without ever leaving it
unusable:

1. :func:`run_import` runs ``neo4j-admin database import full`` (``org.neo4j.cli.AdminTool``, the
   installed jars, the same JVM as the server) with a configuration of its own whose data folder is
   the staging folder ``<home>/rebuild/store/data``. The database is not touched: an import that
   fails (bad input, no disk, killed) leaves it as it was, and the staging folder is deleted. The
   server stops meanwhile (:class:`Stopping`, every log has been checked by then), and after a
   failed import it is started again on the same database (:func:`restart_after_failure`).
2. :func:`swap_in` (the server stopped), renames the database's two folders
   (``data/databases/neo4j`` and ``data/transactions/neo4j``) into ``<home>/rebuild/backup``,
   renames the staged ones into their place (same file system: renames, no copies), starts the
   server and runs the caller's ``finish`` (schema, the nodes the importer cannot write, a count
   check). If anything of that fails, or is interrupted with Ctrl-C, the server is stopped, the
   new folders are deleted, the backup is renamed back and the server started on it again; the
   error says so. After a success the backup is deleted.

The only window in which neither database is in place is between two renames; a process killed
with SIGKILL right there leaves the old database in ``<home>/rebuild/backup``, and the next rebuild
refuses to start until it is moved back (the message says how).
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import os
import re
import shutil
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from mhbp.errors import ServerError
from mhbp.graphdb import cds as _neo4j_cds
from mhbp.graphdb import server as neo4j_server
from mhbp.graphdb.conf import ServerConfig, write_conf
from mhbp.graphdb.install import ensure_installed, find_java
from mhbp.graphdb.proc import last_error

DATABASE = "neo4j"
"""Community edition's one user database."""
STORE_FOLDERS = ("databases", "transactions")
"""The folders of ``data/`` that hold one database (``<folder>/neo4j``)."""
IMPORTER_HEAP = "2g"

READ_BUFFER_MIB = 4
"""The importer's default ``--read-buffer-size`` (MiB)."""


def read_buffer_mib(multiline: Sequence[Path]) -> int:
    """The read buffer the importer needs for ``multiline`` files: its default, or the largest such
    file and one MiB more. With a smaller buffer the importer splits a file of multi-line fields
    inside a field and reads the rest of a macro-action's source text as the next columns (seen with
    4.3 MB Action files of 30-minute runs: "Not an integer: \"self.function_0005(motor)\"")."""
    largest = max((p.stat().st_size for p in multiline), default=0)
    return max(READ_BUFFER_MIB, -(-largest // 2**20) + 1)
C1_ONLY_BELOW = 20_000_000
"""Below this many nodes and relationships the importer's JVM compiles with C1 only
(``-XX:TieredStopAtLevel=1``): on the 3-hour experiment-11 log (58k nodes, 78k relationships) that
halved its CPU time (11.5 → 5.4 s; the C2 compiler's threads cost more than they gain in a short run)."""
_SAFE_PATH = re.compile(r"[A-Za-z0-9._/-]+")
"""Characters a file path may have on the importer's command line (it reads file lists as
comma-separated regular expressions)."""
_STAGE = re.compile(r"^\((\d+)/(\d+)\)\s+(.+?)\s+\d{4}-\d\d-\d\d")
_PERCENT = re.compile(r"\s(\d{1,3})% ∆")
_IMPORTED = re.compile(r"^\s+(\d+) (nodes|relationships|properties)\s*$")
_DONE = re.compile(r"^IMPORT DONE in (.+?)\.\s*$")
_UNITS = {"ms": 0.001, "s": 1.0, "m": 60.0, "h": 3600.0, "d": 86400.0}


@dataclass(frozen=True)
class Staging:
    """The folders of one rebuild under the server's home."""

    root: Path

    @classmethod
    def of(cls, cfg: ServerConfig) -> Staging:
        return cls(cfg.home / "rebuild")

    @property
    def store_home(self) -> Path:
        """The importer's ``NEO4J_HOME``: ``conf/``, ``data/`` (the new store), ``logs/``."""
        return self.root / "store"

    @property
    def backup(self) -> Path:
        return self.root / "backup"

    def files(self) -> Path:
        """Where the CSV files go: here, or a temporary folder when this path would confuse the importer."""
        if _SAFE_PATH.fullmatch(str(self.root)):
            return self.root / "files"
        return Path(tempfile.mkdtemp(prefix="mhbp-rebuild-"))

    def staged(self, folder: str) -> Path:
        return self.store_home / "data" / folder / DATABASE


@dataclass(frozen=True)
class ImportReport:
    nodes: int
    relationships: int
    properties: int
    seconds: float
    """Wall time of the importer's process."""
    work_seconds: float
    """The importer's own ``IMPORT DONE in …``: the import without the JVM's start and set-up."""


def _duration(text: str) -> float:
    """``"1m 2s 300ms"`` → 62.3."""
    return sum(int(n) * _UNITS[u] for n, u in re.findall(r"(\d+)(ms|s|m|h|d)\b", text))


@contextlib.contextmanager
def rebuild_lock(cfg: ServerConfig) -> Iterator[Staging]:
    """One rebuild at a time per server home; a backup left by a killed rebuild is refused first."""
    (cfg.home / "run").mkdir(parents=True, exist_ok=True)
    staging = Staging.of(cfg)
    with open(cfg.home / "run" / "rebuild.lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ServerError(f"another 'mhbp project --rebuild' is running on {cfg.home}",
                              hint="wait for it to finish") from None
        if staging.backup.exists() and any(staging.backup.rglob(DATABASE)):
            raise ServerError(
                f"a rebuild was interrupted while swapping databases: the previous database is in {staging.backup}",
                hint=f"stop the server ('mhbp db stop'), move {staging.backup}/databases/{DATABASE} and "
                     f"{staging.backup}/transactions/{DATABASE} back into {cfg.data_dir} (replacing what is there), "
                     f"delete {staging.root} and start it again",
            )
        shutil.rmtree(staging.root, ignore_errors=True)
        try:
            yield staging
        finally:
            shutil.rmtree(staging.root, ignore_errors=True)


def _list(paths: list[Path]) -> str:
    for path in paths:
        if not _SAFE_PATH.fullmatch(str(path)):
            raise ServerError(f"the bulk importer cannot be given the file {path} (only letters, digits and ._/- are safe)",
                              hint="set XDG_DATA_HOME and TMPDIR to plain paths")
    return ",".join(str(p) for p in paths)


def import_command(java: Path, classpath: str, staging: Staging, nodes: dict[str, list[Path]],
                   relationships: dict[str, list[Path]], multiline: list[Path], jvm_flags: list[str]) -> list[str]:
    """The importer's command line: CSV with integer ids, strict (no bad entry tolerated)."""
    cmd = [
        str(java), f"-Xmx{IMPORTER_HEAP}", *jvm_flags, "-cp", classpath, "org.neo4j.cli.AdminTool",
        "database", "import", "full", DATABASE,  # the database first: Neo4j 5.26 reads a name after the options as a file
        "--verbose",  # only then does a failure name its cause (into the log file, not the terminal)
        "--input-type=csv", "--id-type=integer", "--array-delimiter=U+001F", "--bad-tolerance=0",
        "--skip-bad-relationships=false", "--skip-duplicate-nodes=false", "--ignore-empty-strings=false",
        "--trim-strings=false", "--normalize-types=true", f"--report-file={staging.root / 'import.report'}",
    ]
    if multiline:
        cmd += ["--multiline-fields-format=v2", f"--multiline-fields={_list(multiline)}",
                f"--read-buffer-size={read_buffer_mib(multiline)}m"]
    cmd += [f"--nodes={label}={_list(files)}" for label, files in nodes.items()]
    cmd += [f"--relationships={rel}={_list(files)}" for rel, files in relationships.items() if len(files) > 1]
    return cmd


def run_import(cfg: ServerConfig, staging: Staging, nodes: dict[str, list[Path]], relationships: dict[str, list[Path]],
               multiline: list[Path], expected: tuple[int, int], on_progress: Callable[[float], None] | None = None,
               ) -> ImportReport:
    """Import the files into the staged store (see the module docstring); the live database is not touched.
    ``expected``: the nodes and relationships the files hold, which the importer must report having
    imported (it also chooses the JIT, see :data:`C1_ONLY_BELOW`)."""
    java = find_java()
    install = ensure_installed(cfg.cache, lambda _m: None)
    staged_cfg = dataclasses.replace(cfg, home=staging.store_home)
    for folder in (staging.root, staged_cfg.data_dir, staged_cfg.logs_dir):
        folder.mkdir(parents=True, exist_ok=True)
    write_conf(staged_cfg, install)
    archive = _neo4j_cds.archive_path(install, java)  # the server's class archive: the importer loads many of its classes
    flags = [f"-XX:SharedArchiveFile={archive}", "-Xshare:auto", "-Xlog:cds=off", "-Xlog:class+path=off"] if archive.is_file() else []
    if sum(expected) < C1_ONLY_BELOW:
        flags.append("-XX:TieredStopAtLevel=1")
    cmd = import_command(java, install.classpath, staging, nodes, relationships, multiline, flags)
    log = staging.root / "import.log"
    began = time.monotonic()
    stage, stages, counts, work = 0, 4, {}, 0.0
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.Popen(cmd, env=neo4j_server._neo4j_env(staged_cfg), cwd=staging.store_home,
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                encoding="utf-8", errors="replace")
        try:
            assert proc.stdout is not None
            for line in proc.stdout:
                out.write(line)
                if (m := _STAGE.match(line)) is not None:
                    stage, stages = int(m.group(1)), int(m.group(2))
                    _report(on_progress, (stage - 1) / stages)
                elif stage and (m := _PERCENT.search(line)) is not None:
                    _report(on_progress, (stage - 1 + int(m.group(1)) / 100) / stages)
                elif (m := _IMPORTED.match(line)) is not None:
                    counts[m.group(2)] = int(m.group(1))
                elif (m := _DONE.match(line)) is not None:
                    work = _duration(m.group(1))
            code = proc.wait()
        except BaseException:
            proc.kill()
            proc.wait()
            raise
    if code != 0:
        kept = cfg.logs_dir / "rebuild-import.log"  # the staging folder goes; the importer's output stays
        cfg.logs_dir.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(log, kept)
        reason = _failure(kept)
        raise ServerError(f"Neo4j's bulk importer failed (exit {code}): {reason}; the database was not changed",
                          hint=f"its whole output is in {kept}")
    if not all(staging.staged(f).is_dir() for f in STORE_FOLDERS):
        raise ServerError(f"Neo4j's bulk importer ended without a store in {staging.store_home / 'data'}; the database was not changed")
    got = (counts.get("nodes", -1), counts.get("relationships", -1))
    if got != expected:
        raise ServerError(f"Neo4j's bulk importer reports {got[0]} nodes and {got[1]} relationships where the files "
                          f"hold {expected[0]} and {expected[1]}; the database was not changed")
    _report(on_progress, 1.0)
    return ImportReport(got[0], got[1], counts.get("properties", 0), time.monotonic() - began, work)


_SOURCE = re.compile(r"data source: .*?source:([^,\]]+)")


def _failure(log: Path) -> str:
    """The root cause of a failed import, and the input file it was reading if it says."""
    reason = last_error(log) or "no error line in its output"
    sources = _SOURCE.findall(log.read_text(encoding="utf-8", errors="replace"))
    return f"{reason} (in {sources[-1].strip()})" if sources else reason


def _report(on_progress: Callable[[float], None] | None, fraction: float) -> None:
    if on_progress is not None:
        on_progress(min(1.0, max(0.0, fraction)))


class Stopping:
    """The server's clean stop, in a thread: a rebuild stops it beside the import (every log is checked
    by then), so the stop's seconds are off the critical path. :meth:`wait` gives its wall seconds."""

    def __init__(self, cfg: ServerConfig, note: Callable[[str], None]) -> None:
        self.cfg, self.note = cfg, note
        self.error: BaseException | None = None
        self.seconds = 0.0
        self._thread = threading.Thread(target=self._stop, name="mhbp-rebuild-stop", daemon=True)
        self._thread.start()

    def _stop(self) -> None:
        began = time.monotonic()
        try:
            self.note(neo4j_server.stop_server(self.cfg))
        except BaseException as exc:  # noqa: BLE001 - handed to the waiting thread
            self.error = exc
        self.seconds = time.monotonic() - began

    def wait(self) -> float:
        self._thread.join()
        if self.error is not None:
            raise self.error
        return self.seconds


def restart_after_failure(cfg: ServerConfig, error: BaseException, note: Callable[[str], None]) -> None:
    """The import failed after the server was stopped: start it again on its untouched database."""
    try:
        neo4j_server.start_server(cfg, progress=note)
    except BaseException as again:  # noqa: BLE001 - the user must hear of both
        raise ServerError(f"{error}; and the server did not start again on it: {again}",
                          hint="start it with 'mhbp db start'") from None


def swap_in(cfg: ServerConfig, staging: Staging, finish: Callable[[], None],
            note: Callable[[str], None] = lambda _m: None, stopped: bool = False) -> dict[str, float]:
    """Put the staged store in place of the database and start the server on it (see the module docstring);
    the server is stopped first unless ``stopped``. Returns the wall seconds of ``stop``, ``start`` and ``finish``."""
    live = {f: cfg.data_dir / f / DATABASE for f in STORE_FOLDERS}
    backup = {f: staging.backup / f / DATABASE for f in STORE_FOLDERS}
    marks = [time.monotonic()]
    if not stopped:
        note(neo4j_server.stop_server(cfg))
    marks.append(time.monotonic())
    kept: list[str] = []
    placed: list[str] = []
    try:
        for folder in STORE_FOLDERS:
            if live[folder].exists():
                backup[folder].parent.mkdir(parents=True, exist_ok=True)
                os.rename(live[folder], backup[folder])
                kept.append(folder)
        for folder in STORE_FOLDERS:
            live[folder].parent.mkdir(parents=True, exist_ok=True)
            os.rename(staging.staged(folder), live[folder])
            placed.append(folder)
        neo4j_server.start_server(cfg, progress=note)
        marks.append(time.monotonic())
        finish()
        marks.append(time.monotonic())
    except BaseException as exc:
        why = str(exc) or type(exc).__name__
        try:
            _restore(cfg, live, backup, kept, placed, note)
        except BaseException as again:  # noqa: BLE001 - whatever broke, the user must learn where the old store is
            raise ServerError(
                f"the rebuilt database failed ({why}) and putting the previous one back failed too ({again})",
                hint=f"the previous database is kept in {staging.backup}: stop the server, move its two folders "
                     f"back into {cfg.data_dir} and start it again",
            ) from None
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise ServerError(f"the rebuilt database failed ({why}); the previous database is back in place and running",
                          hint=f"see {cfg.console_log}") from None
    shutil.rmtree(staging.backup, ignore_errors=True)
    times = {"start": marks[2] - marks[1], "finish": marks[3] - marks[2]}
    return times if stopped else {"stop": marks[1] - marks[0], **times}


def _restore(cfg: ServerConfig, live: dict[str, Path], backup: dict[str, Path], kept: list[str], placed: list[str],
             note: Callable[[str], None]) -> None:
    note(neo4j_server.stop_server(cfg))
    for folder in placed:
        shutil.rmtree(live[folder])
    for folder in kept:
        os.rename(backup[folder], live[folder])
    neo4j_server.start_server(cfg, progress=note)
