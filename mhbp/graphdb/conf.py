"""Settings of the local Neo4j server: its folders, ports, memory, and the ``neo4j.conf`` written from them.

Memory (the defaults of :class:`ServerConfig`; this machine has 24 GiB and 2 cores shared with other
work, so the server takes what a 1M-node run needs, not what it could): a heap of 1 GiB growing to
3 GiB, a 1 GiB page cache, at most 2 GiB for all transactions together and 1 GiB for any one.

* A 1M-node run (``bench/decision_latency.py --sizes 1000000``) is about 1.1 GiB on disk: 0.45 GiB
  of properties, 0.55 GiB of indexes, 30 MiB of node and relationship records. A 1 GiB page cache
  holds what a Decision cycle touches (the indexes it seeks, the properties of the nodes it reads),
  so its reads do not wait for the disk.
* The projector's batches and the reads of a cycle take a few MiB each; what once took the whole
  transaction pool (1.4 GiB, 70% of a 2 GiB heap, "MemoryPoolOutOfMemoryError" on a projector batch
  at 1M nodes) were the big queries beside them (the thesis's unbounded fig. 37 path query, another
  user's work on a shared server). A 1 GiB cap per transaction stops such a query alone, with a
  clear error, and leaves the other 1 GiB of the 2 GiB pool to the projector and the engine; the
  3 GiB heap leaves the pool's 2 GiB plus room for the server's own caches.
* Worst case, the process stays near 4.5 GiB (heap, page cache, the JVM's own), a fifth of the
  machine; at rest it holds about 1.5 GiB.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from mhbp import paths
from mhbp.graphdb.install import Install
from mhbp.errors import ServerError

DEFAULT_BOLT_PORT = 7687
DEFAULT_HTTP_PORT = 7474
START_TIMEOUT_S = 180.0


def _port_from_env(name: str, default: int) -> int:
    raw = os.environ.get(name)
    if raw is None or raw.strip() == "":
        return default
    try:
        port = int(raw)
    except ValueError:
        port = -1
    if not 1 <= port <= 65535:
        raise ServerError(f"{name}={raw!r} is not a TCP port", hint=f"set {name} to a number from 1 to 65535, or unset it for {default}")
    return port


@dataclass(frozen=True)
class ServerConfig:
    """Where the local server lives and how it listens; ``from_env()`` reads the environment."""

    home: Path
    cache: Path
    bolt_port: int = DEFAULT_BOLT_PORT
    http_port: int = DEFAULT_HTTP_PORT
    heap_initial: str = "1g"
    heap_max: str = "3g"
    pagecache: str = "1g"
    transaction_total_max: str = "2g"
    """``dbms.memory.transaction.total.max``: all transactions together (see the module text)."""
    transaction_max: str = "1g"
    """``db.memory.transaction.max``: any one transaction."""
    start_timeout: float = START_TIMEOUT_S
    extra_jvm: tuple[str, ...] = field(default=())
    class_archive: bool = True  # use (or create) the JVM class-data-sharing archive, see mhbp._neo4j_cds

    @classmethod
    def from_env(cls) -> ServerConfig:
        bolt = _port_from_env("MHBP_BOLT_PORT", DEFAULT_BOLT_PORT)
        http = _port_from_env("MHBP_HTTP_PORT", DEFAULT_HTTP_PORT)
        if bolt == http:
            raise ServerError(f"MHBP_BOLT_PORT and MHBP_HTTP_PORT are both {bolt}", hint="give Bolt and HTTP different ports")
        return cls(home=paths.data_home() / "neo4j", cache=paths.cache_dir(), bolt_port=bolt, http_port=http)

    @property
    def conf_dir(self) -> Path:
        return self.home / "conf"

    @property
    def data_dir(self) -> Path:
        return self.home / "data"

    @property
    def logs_dir(self) -> Path:
        return self.home / "logs"

    @property
    def console_log(self) -> Path:
        return self.logs_dir / "console.log"

    @property
    def state_file(self) -> Path:
        return self.home / "run" / "state.json"

    @property
    def password_file(self) -> Path:
        return self.home / "password"


def write_conf(cfg: ServerConfig, install: Install) -> None:
    """Write ``conf/neo4j.conf``: loopback only, auth on, usage reporting off, the memory settings."""
    cfg.conf_dir.mkdir(parents=True, exist_ok=True)
    lines = [
        "# Written by mhbp at every 'mhbp db start'; edits are overwritten.",
        "server.default_listen_address=127.0.0.1",
        "server.default_advertised_address=127.0.0.1",
        "server.bolt.enabled=true",
        f"server.bolt.listen_address=127.0.0.1:{cfg.bolt_port}",
        f"server.bolt.advertised_address=127.0.0.1:{cfg.bolt_port}",  # what Neo4j Browser connects to
        "server.http.enabled=true",
        f"server.http.listen_address=127.0.0.1:{cfg.http_port}",
        f"server.http.advertised_address=127.0.0.1:{cfg.http_port}",
        "server.https.enabled=false",
        "dbms.security.auth_enabled=true",
        "dbms.usage_report.enabled=false",
        f"server.memory.heap.initial_size={cfg.heap_initial}",
        f"server.memory.heap.max_size={cfg.heap_max}",
        f"server.memory.pagecache.size={cfg.pagecache}",
        f"dbms.memory.transaction.total.max={cfg.transaction_total_max}",
        f"db.memory.transaction.max={cfg.transaction_max}",
        f"server.directories.data={cfg.data_dir}",
        f"server.directories.logs={cfg.logs_dir}",
        f"server.directories.plugins={install.plugins}",
        f"server.directories.run={cfg.home / 'run'}",
        "dbms.security.procedures.unrestricted=apoc.*",
        "",
    ]
    (cfg.conf_dir / "neo4j.conf").write_text("\n".join(lines), encoding="utf-8")
