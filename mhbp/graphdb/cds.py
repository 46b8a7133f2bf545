"""A class-data-sharing archive for the server JVM: about a third less CPU at every start after the first.

The first start of an install asks the JVM to dump the classes it loaded into a private file when
it exits (``-XX:ArchiveClassesAtExit``); after a clean stop that file is moved into place
atomically, and later starts map it (``-XX:SharedArchiveFile``). A JVM that cannot use an archive
(another Java, a damaged file) ignores it with a warning and starts as usual.
"""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

from mhbp.graphdb.install import Install


def archive_path(install: Install, java: Path) -> Path:
    """The archive for this install and this Java (keyed by the JVM library's path, size and time)."""
    real = java.resolve()
    jvm = real.parent.parent / "lib" / "server" / "libjvm.so"
    probe = jvm if jvm.is_file() else real
    st = probe.stat()
    key = hashlib.sha256(f"{probe}:{st.st_size}:{st.st_mtime_ns}".encode()).hexdigest()[:12]
    return install.root / "cds" / f"server-{key}.jsa"


def jvm_flags(archive: Path) -> tuple[list[str], Path | None]:
    """JVM flags that use the archive, or dump one; and the dump file to adopt after a clean stop."""
    if archive.is_file():
        return [f"-XX:SharedArchiveFile={archive}"], None
    archive.parent.mkdir(parents=True, exist_ok=True)
    dump = archive.with_name(f"{archive.stem}.dump-{os.getpid()}-{time.time_ns()}.jsa")
    return [f"-XX:ArchiveClassesAtExit={dump}"], dump


def adopt(dump: Path | None, archive: Path | None, clean: bool) -> None:
    """After the server ended: move a complete dump into place (first one wins), else delete it."""
    if dump is None or not dump.exists():
        return
    if clean and archive is not None and not archive.exists() and dump.stat().st_size > 0:
        os.replace(dump, archive)  # running JVMs keep the inode they mapped
    else:
        dump.unlink(missing_ok=True)
