"""Install Neo4j Community and APOC core from Maven Central into the cache, once.

Maven resolves one small generated POM (Neo4j, APOC core, APOC common, Neo4j Browser) and copies every jar into
``<cache>/neo4j-<version>/lib``; the APOC core jar is moved to ``plugins/`` (Neo4j finds
procedures only there). The server runs with ``lib/*:plugins/*`` on its classpath: APOC core
must be visible to the main class loader too, or its extension (triggers) fails at start.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import re
import shutil
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from mhbp.errors import ServerError

NEO4J_VERSION = "5.26.19"
APOC_VERSION = "5.26.19"  # the newest apoc-core 5.26.x on Maven Central; Neo4j is matched to it
BROWSER_VERSION = "5.24.0"  # the newest org.neo4j.client:neo4j-browser on Maven Central; served over HTTP
MIN_JAVA = 17
_MARKER = "installed.txt"

_POM = """<?xml version="1.0" encoding="UTF-8"?>
<project xmlns="http://maven.apache.org/POM/4.0.0">
  <modelVersion>4.0.0</modelVersion>
  <groupId>local.mhbp</groupId>
  <artifactId>neo4j-runtime</artifactId>
  <version>1</version>
  <packaging>pom</packaging>
  <dependencies>
    <dependency><groupId>org.neo4j</groupId><artifactId>neo4j</artifactId><version>{neo4j}</version></dependency>
    <dependency><groupId>org.neo4j.procedure</groupId><artifactId>apoc-core</artifactId><version>{apoc}</version></dependency>
    <dependency><groupId>org.neo4j.procedure</groupId><artifactId>apoc-common</artifactId><version>{apoc}</version></dependency>
    <dependency><groupId>org.neo4j.client</groupId><artifactId>neo4j-browser</artifactId><version>{browser}</version></dependency>
  </dependencies>
</project>
"""


def _pom() -> str:
    return _POM.format(neo4j=NEO4J_VERSION, apoc=APOC_VERSION, browser=BROWSER_VERSION)


def _recipe() -> str:
    """First line of the install marker: an install made from another POM is redone."""
    return "recipe " + hashlib.sha256(_pom().encode()).hexdigest()[:16]


def _is_installed(root: Path) -> bool:
    try:
        return (root / _MARKER).read_text(encoding="utf-8").splitlines()[0] == _recipe()
    except (OSError, IndexError):
        return False


@dataclass(frozen=True)
class Install:
    """An installed Neo4j: jars in ``lib``, APOC in ``plugins``."""

    root: Path

    @property
    def lib(self) -> Path:
        return self.root / "lib"

    @property
    def plugins(self) -> Path:
        return self.root / "plugins"

    @property
    def classpath(self) -> str:
        return f"{self.lib}/*{os.pathsep}{self.plugins}/*"

    def size_bytes(self) -> int:
        return sum(p.stat().st_size for p in self.root.rglob("*.jar"))


def install_root(cache: Path) -> Path:
    return cache / f"neo4j-{NEO4J_VERSION}-apoc-{APOC_VERSION}"


def find_java() -> Path:
    """The ``java`` to run Neo4j with (``$JAVA_HOME/bin/java``, else ``PATH``), checked to be >= 17."""
    home = os.environ.get("JAVA_HOME")
    candidate = Path(home) / "bin" / "java" if home else None
    if candidate is None or not candidate.is_file():
        found = shutil.which("java")
        candidate = Path(found) if found else None
    if candidate is None:
        raise ServerError(
            f"Neo4j {NEO4J_VERSION} needs Java {MIN_JAVA} or newer, but no 'java' was found "
            f"(JAVA_HOME={home or 'unset'}, and none on PATH)",
            hint="install it, e.g. 'apt-get install openjdk-17-jre-headless', or run scripts/setup.sh as root",
        )
    major, text = java_major(candidate)
    if major < MIN_JAVA:
        raise ServerError(
            f"Neo4j {NEO4J_VERSION} needs Java {MIN_JAVA} or newer, but {candidate} is Java {major} ({text})",
            hint="install Java 17 or 21 and put it first on PATH or in JAVA_HOME",
        )
    return candidate


def java_major(java: Path) -> tuple[int, str]:
    """The major version of ``java`` and its version line."""
    try:
        out = subprocess.run([str(java), "-version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ServerError(f"cannot run {java} -version: {exc}", hint="check the Java installation") from None
    text = (out.stderr or out.stdout).strip().splitlines()
    first = text[0] if text else ""
    match = re.search(r'version "(\d+)(?:\.(\d+))?', first)
    if not match:
        raise ServerError(f"cannot read the Java version from {java}: {first!r}", hint="check the Java installation")
    major = int(match.group(1))
    if major == 1 and match.group(2):  # "1.8.0_292" style
        major = int(match.group(2))
    return major, first


def ensure_installed(cache: Path, progress: Callable[[str], None]) -> Install:
    """The cached install, fetched with Maven first if missing (a lock keeps installs apart)."""
    root = install_root(cache)
    if _is_installed(root):
        return Install(root)
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / "install.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if _is_installed(root):
            return Install(root)
        return _install(root, progress)


def _install(root: Path, progress: Callable[[str], None]) -> Install:
    mvn = shutil.which("mvn")
    if mvn is None:
        raise ServerError(
            f"installing Neo4j {NEO4J_VERSION} needs Maven ('mvn'), which is not on PATH",
            hint="install it, e.g. 'apt-get install maven', or run scripts/setup.sh as root",
        )
    find_java()
    work = root.with_name(root.name + f".partial-{os.getpid()}")
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    (work / "pom.xml").write_text(_pom(), encoding="utf-8")
    progress(
        f"Installing Neo4j Community {NEO4J_VERSION} and APOC core {APOC_VERSION} from Maven Central "
        f"into {root} (about 140 MB, once; this takes a minute or two) ..."
    )
    started = time.monotonic()
    cmd = [mvn, "-B", "-q", "-f", str(work / "pom.xml"), "dependency:copy-dependencies", "-DoutputDirectory=lib"]
    try:
        out = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=1800)
    except subprocess.TimeoutExpired:
        shutil.rmtree(work, ignore_errors=True)
        raise ServerError("Maven did not finish fetching Neo4j within 30 minutes", hint="check the network to Maven Central") from None
    if out.returncode != 0:
        shutil.rmtree(work, ignore_errors=True)
        tail = "\n".join((out.stdout + out.stderr).strip().splitlines()[-15:])
        raise ServerError(
            f"Maven could not fetch Neo4j {NEO4J_VERSION} / APOC {APOC_VERSION} (exit {out.returncode}):\n{tail}",
            hint="check the network to Maven Central and ~/.m2/settings.xml, then run 'mhbp db start' again",
        )
    apoc = work / "lib" / f"apoc-core-{APOC_VERSION}.jar"
    if not apoc.is_file() or not (work / "lib" / f"neo4j-{NEO4J_VERSION}.jar").is_file():
        shutil.rmtree(work, ignore_errors=True)
        raise ServerError(f"Maven finished but the Neo4j or APOC jar is missing in {work / 'lib'}", hint="report this as a bug")
    (work / "plugins").mkdir()
    apoc.rename(work / "plugins" / apoc.name)
    jars = sorted(p.name for p in work.rglob("*.jar"))
    (work / _MARKER).write_text(
        f"{_recipe()}\nneo4j {NEO4J_VERSION}\napoc {APOC_VERSION}\nbrowser {BROWSER_VERSION}\njars {len(jars)}\n" + "".join(f"{j}\n" for j in jars),
        encoding="utf-8",
    )
    shutil.rmtree(root, ignore_errors=True)
    work.rename(root)
    install = Install(root)
    progress(f"Installed {len(jars)} jars ({install.size_bytes() / 1e6:.0f} MB) in {time.monotonic() - started:.0f} s.")
    return install
