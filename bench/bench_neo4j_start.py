"""Time the local Neo4j: cold install + start, first start on a warm cache, and a warm restart.

    .venv/bin/python bench/bench_neo4j_start.py          # warm cache only (no download), --repeats 3
    .venv/bin/python bench/bench_neo4j_start.py --cold   # also a cold start: empty cache and Maven repo

Everything runs in temporary folders on free ports, side by side in one run; nothing of the user's
server is touched. ``--cold`` downloads about 120 MB from Maven Central.
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from mhbp import paths
from mhbp.graphdb import server as neo4j_server
from mhbp.graphdb.install import install_root
from mhbp.graphdb.server import ServerConfig


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _config(home: Path, cache: Path) -> ServerConfig:
    return ServerConfig(home=home, cache=cache, bolt_port=_free_port(), http_port=_free_port())


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time the process has used so far."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _timed_start(cfg: ServerConfig) -> tuple[float, float]:
    """Wall seconds until Bolt answered, and the server JVM's CPU seconds by then."""
    began = time.monotonic()
    st = neo4j_server.start_server(cfg, progress=lambda _m: None)
    took = time.monotonic() - began
    cpu = _cpu_seconds(st.pid) if st.pid else float("nan")
    neo4j_server.stop_server(cfg)
    return took, cpu


def _du(path: Path, pattern: str = "*") -> int:
    return sum(p.stat().st_size for p in path.rglob(pattern) if p.is_file())


def _sizes(root: Path) -> str:
    return f"jars {_du(root, '*.jar') / 1e6:.1f} MB, class archive {_du(root, '*.jsa') / 1e6:.1f} MB, in {root}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cold", action="store_true", help="also time a start with an empty cache and Maven repository")
    parser.add_argument("--repeats", type=int, default=3, help="warm restarts to time (the median is shown)")
    args = parser.parse_args()
    base = Path(tempfile.mkdtemp(prefix="mhbp-bench-neo4j-"))
    rows: list[tuple[str, tuple[float, float]]] = []
    try:
        if args.cold:
            cache = base / "cold-cache"
            os.environ["MAVEN_OPTS"] = f"{os.environ.get('MAVEN_OPTS', '')} -Dmaven.repo.local={base / 'm2'}".strip()
            rows.append(("cold: install (empty cache + Maven repo) + first start", _timed_start(_config(base / "cold-home", cache))))
            print(f"cold install: {_sizes(install_root(cache))}")
            del os.environ["MAVEN_OPTS"]
        cache = paths.cache_dir()
        home = base / "warm-home"
        rows.append(("warm cache, first start (new data, sets password)", _timed_start(_config(home, cache))))
        with_cds: list[tuple[float, float]] = []
        without: list[tuple[float, float]] = []
        for _ in range(max(1, args.repeats)):  # interleaved, so both see the same machine load
            with_cds.append(_timed_start(_config(home, cache)))
            without.append(_timed_start(replace(_config(home, cache), class_archive=False)))
        n = len(with_cds)
        rows.append((f"warm restart, no class archive, median of {n}", sorted(without)[n // 2]))
        rows.append((f"warm restart (existing data), median of {n}", sorted(with_cds)[n // 2]))
        print(f"shared cache: {_sizes(install_root(cache))}")
        print(f"Neo4j {neo4j_server.NEO4J_VERSION}, APOC {neo4j_server.APOC_VERSION}")
        reference = rows[-1][1][0]
        print(f"{'':58s} {'wall s':>8s} {'JVM CPU s':>10s}  wall vs warm restart")
        for name, (seconds, cpu) in rows:
            print(f"{name:58s} {seconds:8.1f} {cpu:10.1f}  {seconds / reference:5.2f}x")
        print(f"load average at the end: {os.getloadavg()[0]:.1f} (1 min)")
    finally:
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
