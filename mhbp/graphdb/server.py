"""The local Neo4j server that ``mhbp db`` manages.

Neo4j Community and APOC core are installed once into ``mhbp.paths.cache_dir()`` (see
``mhbp._neo4j_install``). The server has its own home under ``mhbp.paths.data_home() / "neo4j"``::

    conf/neo4j.conf   written at every start from the settings below
    data/             the databases (``mhbp db reset`` wipes it)
    logs/             console.log (the server's output), neo4j.log, debug.log, ...
    run/state.json    pid and ports of the running server
    password          the generated password of user ``neo4j`` (mode 0600, never printed)

It listens on 127.0.0.1 only: Bolt on ``MHBP_BOLT_PORT`` (7687), HTTP on ``MHBP_HTTP_PORT`` (7474).
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import neo4j

from mhbp.cypher import load
from mhbp.graphdb import cds as _neo4j_cds
from mhbp.graphdb.conf import DEFAULT_BOLT_PORT, DEFAULT_HTTP_PORT, ServerConfig, write_conf
from mhbp.graphdb.install import APOC_VERSION, NEO4J_VERSION, Install, ensure_installed, find_java
from mhbp.graphdb.proc import is_server, last_error, port_answers, port_in_use, terminate
from mhbp.errors import ServerError
from mhbp.graphdb.settings import Neo4jSettings

USERNAME = "neo4j"
STOP_TIMEOUT_S = 120.0  # a first stop also writes the class archive (see _neo4j_cds)

_JVM_FLAGS = (
    "-XX:+UseG1GC",
    "-XX:-OmitStackTraceInFastThrow",
    "-XX:+ExitOnOutOfMemoryError",
    "-Dfile.encoding=UTF-8",
    "--add-opens=java.base/java.nio=ALL-UNNAMED",
    "--add-opens=java.base/java.io=ALL-UNNAMED",
    "--add-opens=java.base/sun.nio.ch=ALL-UNNAMED",
    "--enable-native-access=ALL-UNNAMED",
    "-Dio.netty.tryReflectionSetAccessible=true",
)


def _progress_to_stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@dataclass(frozen=True)
class ServerStatus:
    """What ``mhbp db status`` shows."""

    running: bool
    uri: str
    pid: int | None
    version: str | None
    apoc: str | None
    data_dir: Path
    log: Path


def _uri(port: int) -> str:
    return f"bolt://127.0.0.1:{port}"


@contextmanager
def _locked(cfg: ServerConfig) -> Iterator[None]:
    (cfg.home / "run").mkdir(parents=True, exist_ok=True)
    os.chmod(cfg.home, 0o700)  # the data and the password file are the user's alone
    with open(cfg.home / "run" / "lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


def _read_state(cfg: ServerConfig) -> dict | None:
    try:
        state = json.loads(cfg.state_file.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(state, dict) or not isinstance(state.get("pid"), int):
        return None
    return state


def _running_state(cfg: ServerConfig) -> dict | None:
    """The state of a live server of this home, or None (a stale state file is removed)."""
    state = _read_state(cfg)
    if state is None:
        return None
    if is_server(state["pid"], cfg.home):
        return state
    cfg.state_file.unlink(missing_ok=True)
    return None


def read_password(cfg: ServerConfig) -> str:
    """The generated password of the local server."""
    try:
        password = cfg.password_file.read_text(encoding="utf-8").strip()
    except FileNotFoundError:
        raise ServerError(
            f"the local Neo4j has data in {cfg.data_dir} but its password file {cfg.password_file} is missing",
            hint="run 'mhbp db reset --yes' to start over with a new password (this deletes the local graph)",
        ) from None
    if not password:
        raise ServerError(f"the password file {cfg.password_file} is empty", hint="run 'mhbp db reset --yes' to start over")
    return password


_ENV_ALLOWED = ("PATH", "HOME", "JAVA_HOME", "LANG", "LANGUAGE", "TZ", "TMPDIR", "USER", "LOGNAME")
"""Variables of the caller the server's JVM may see (plus ``LC_*``); nothing else, never ``NEO4J_PASSWORD``."""


def _neo4j_env(cfg: ServerConfig) -> dict[str, str]:
    """A minimal environment for the JVM: the allow-listed variables of the caller, and the server's home."""
    env = {k: v for k, v in os.environ.items() if k in _ENV_ALLOWED or k.startswith("LC_")}
    env["NEO4J_HOME"] = str(cfg.home)
    env["NEO4J_CONF"] = str(cfg.conf_dir)
    return env


def new_password() -> str:
    """A fresh password of 192 random bits, in hex.

    Hex, because the admin tool reads it from an ``@file`` as a command-line argument: a password that
    began with ``-`` (one ``token_urlsafe`` in 64) was taken for an option and failed the first start.
    """
    return secrets.token_hex(24)


def _initialise(cfg: ServerConfig, java: Path, install: Install) -> None:
    """First start (or after reset): generate the password and set it offline."""
    cfg.password_file.unlink(missing_ok=True)
    fd = os.open(cfg.password_file, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as out:
        out.write(new_password() + "\n")
    os.chmod(cfg.password_file, 0o600)
    # "@file" makes the admin tool read the password from the file: it never appears in argv or a log.
    cmd = [str(java), "-cp", install.classpath, "org.neo4j.cli.AdminTool", "dbms", "set-initial-password", f"@{cfg.password_file}"]
    out = subprocess.run(cmd, env=_neo4j_env(cfg), cwd=cfg.home, capture_output=True, text=True, timeout=300)
    if out.returncode != 0:
        cfg.password_file.unlink(missing_ok=True)
        tail = "\n".join((out.stdout + out.stderr).strip().splitlines()[-8:])
        raise ServerError(f"Neo4j's admin tool could not set the initial password (exit {out.returncode}):\n{tail}", hint=f"check {cfg.home}")


def _check_ports(cfg: ServerConfig) -> None:
    for name, port in (("MHBP_BOLT_PORT", cfg.bolt_port), ("MHBP_HTTP_PORT", cfg.http_port)):
        if port_in_use(port):
            raise ServerError(
                f"port {port} on 127.0.0.1 is already taken by another program (perhaps another Neo4j)",
                hint=f"stop that program, or choose a free port with {name}=<port>",
            )


def start_server(cfg: ServerConfig | None = None, progress: Callable[[str], None] = _progress_to_stderr) -> ServerStatus:
    """Install if needed, then start the server and wait until Bolt answers. Idempotent."""
    cfg = cfg or ServerConfig.from_env()
    with _locked(cfg):
        state = _running_state(cfg)
        if state is not None:
            progress(f"Neo4j is already running at {_uri(state['bolt_port'])} (pid {state['pid']}).")
            return server_status(cfg)
        java = find_java()
        install = ensure_installed(cfg.cache, progress)
        _check_ports(cfg)
        for folder in (cfg.data_dir, cfg.logs_dir):
            folder.mkdir(parents=True, exist_ok=True)
        write_conf(cfg, install)
        if not (cfg.data_dir / "dbms" / "auth.ini").is_file() and not (cfg.data_dir / "databases").exists():
            _initialise(cfg, java, install)
        password = read_password(cfg)
        progress(f"Starting Neo4j {NEO4J_VERSION} at {_uri(cfg.bolt_port)} (home {cfg.home}) ...")
        began = time.monotonic()
        archive = _neo4j_cds.archive_path(install, java)
        cds_flags, dump = _neo4j_cds.jvm_flags(archive) if cfg.class_archive else ([], None)
        proc = _spawn(cfg, java, install, cds_flags)
        state = {"pid": proc.pid, "bolt_port": cfg.bolt_port, "http_port": cfg.http_port, "version": NEO4J_VERSION,
                 "cds_archive": str(archive), "cds_dump": str(dump) if dump else None}
        cfg.state_file.write_text(json.dumps(state), encoding="utf-8")
        try:
            _wait_for_bolt(cfg, proc, password)
        except ServerError:
            if proc.poll() is not None:
                _neo4j_cds.adopt(dump, None, clean=False)
            raise
        progress(f"Neo4j is running at {_uri(cfg.bolt_port)} (pid {proc.pid}, ready in {time.monotonic() - began:.1f} s).")
    return server_status(cfg)


def _spawn(cfg: ServerConfig, java: Path, install: Install, cds_flags: list[str]) -> subprocess.Popen:
    cmd = [
        str(java),
        f"-Xms{cfg.heap_initial}",
        f"-Xmx{cfg.heap_max}",
        *_JVM_FLAGS,
        *cds_flags,
        *cfg.extra_jvm,
        "-cp",
        install.classpath,
        "org.neo4j.server.CommunityEntryPoint",
        f"--home-dir={cfg.home}",
        f"--config-dir={cfg.conf_dir}",
        "--console-mode",
    ]
    if cfg.console_log.exists():  # keep the previous start's output, so errors read are this start's
        cfg.console_log.replace(cfg.console_log.with_name("console.previous.log"))
    with open(cfg.console_log, "wb") as log:
        return subprocess.Popen(
            cmd, env=_neo4j_env(cfg), cwd=cfg.home, stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True,  # survives the mhbp process and its terminal
        )


def _wait_for_bolt(cfg: ServerConfig, proc: subprocess.Popen, password: str) -> None:
    deadline = time.monotonic() + cfg.start_timeout
    logs = f"{cfg.console_log} (and {cfg.logs_dir / 'debug.log'})"
    while True:
        code = proc.poll()
        if code is not None:
            cfg.state_file.unlink(missing_ok=True)
            reason = last_error(cfg.console_log)
            raise ServerError(
                f"Neo4j stopped while starting (exit code {code}); its log is {logs}" + (f": {reason}" if reason else ""),
                hint="read that log; 'mhbp db reset --yes' starts over with an empty database",
            )
        if port_answers(cfg.bolt_port) and _bolt_ready(cfg, cfg.bolt_port, password):
            return
        if time.monotonic() > deadline:
            terminate(proc.pid, cfg.home, STOP_TIMEOUT_S)
            proc.poll()
            cfg.state_file.unlink(missing_ok=True)
            raise ServerError(
                f"Neo4j did not answer on Bolt port {cfg.bolt_port} within {cfg.start_timeout:.0f} s and was stopped; its log is {logs}",
                hint="read that log; a slow machine may just need another 'mhbp db start'",
            )
        time.sleep(0.5)


def _bolt_ready(cfg: ServerConfig, port: int, password: str) -> bool:
    """True when Bolt on ``port`` accepts the password; a refused password is a clear error."""
    with neo4j.GraphDatabase.driver(_uri(port), auth=(USERNAME, password)) as driver:
        try:
            driver.verify_connectivity()
        except neo4j.exceptions.AuthError:
            raise ServerError(
                f"the local Neo4j at {_uri(port)} refused the password in {cfg.password_file}",
                hint="the password file does not belong to this database; 'mhbp db reset --yes' starts over",
            ) from None
        except (neo4j.exceptions.ServiceUnavailable, neo4j.exceptions.DriverError, OSError):
            return False
    return True


def stop_server(cfg: ServerConfig | None = None) -> str:
    """Stop the server cleanly (SIGTERM, then SIGKILL after two minutes); a message says what happened."""
    cfg = cfg or ServerConfig.from_env()
    with _locked(cfg):
        state = _running_state(cfg)
        if state is None:
            return "Neo4j is not running."
        clean = terminate(state["pid"], cfg.home, STOP_TIMEOUT_S)
        cfg.state_file.unlink(missing_ok=True)
        dump, archive = state.get("cds_dump"), state.get("cds_archive")
        _neo4j_cds.adopt(Path(dump) if dump else None, Path(archive) if archive else None, clean)
    if not clean:
        return f"Neo4j (pid {state['pid']}) did not stop within {STOP_TIMEOUT_S:.0f} s and was killed; see {cfg.console_log}."
    return f"Neo4j (pid {state['pid']}) stopped."


def server_status(cfg: ServerConfig | None = None) -> ServerStatus:
    """Whether the server runs, and its URI, pid, version and data folder."""
    cfg = cfg or ServerConfig.from_env()
    state = _running_state(cfg)
    if state is None:
        return ServerStatus(False, _uri(cfg.bolt_port), None, None, None, cfg.data_dir, cfg.console_log)
    uri = _uri(state["bolt_port"])
    password = read_password(cfg)
    if not _bolt_ready(cfg, state["bolt_port"], password):
        return ServerStatus(True, uri, state["pid"], None, None, cfg.data_dir, cfg.console_log)
    version, apoc = _versions(uri, password)
    return ServerStatus(True, uri, state["pid"], version, apoc, cfg.data_dir, cfg.console_log)


def _versions(uri: str, password: str) -> tuple[str | None, str | None]:
    # a plain driver, as for the readiness check: the server answered Bolt with this password already
    driver = neo4j.GraphDatabase.driver(uri, auth=(USERNAME, password))
    try:
        records, _, _ = driver.execute_query(load("db_components"), database_="system")
        version = ", ".join(f"{r['name']} {'/'.join(r['versions'])} {r['edition']}" for r in records)
        try:
            apoc_records, _, _ = driver.execute_query(load("db_apoc_version"), database_="neo4j")
            apoc = str(apoc_records[0]["version"])
        except neo4j.exceptions.Neo4jError:
            apoc = None
    finally:
        driver.close()
    return version, apoc


def reset_server(cfg: ServerConfig | None = None) -> str:
    """Stop the server if it runs, then delete its data folder and password (the next start makes new ones)."""
    cfg = cfg or ServerConfig.from_env()
    stopped = stop_server(cfg)
    with _locked(cfg):
        shutil.rmtree(cfg.data_dir, ignore_errors=True)
        cfg.password_file.unlink(missing_ok=True)
    return f"{stopped} Deleted {cfg.data_dir} and the password file."


def local_settings(start: bool = True, cfg: ServerConfig | None = None) -> Neo4jSettings:
    """Connection settings of the local server, starting it first when ``start`` (else it must run)."""
    cfg = cfg or ServerConfig.from_env()
    state = _running_state(cfg)
    if state is None:
        if not start:
            raise ServerError(
                f"the local Neo4j is not running (home {cfg.home})",
                hint="start it with 'mhbp db start', or set NEO4J_URI to use another server",
            )
        start_server(cfg)
        state = _running_state(cfg)
        if state is None:
            raise ServerError(f"the local Neo4j stopped right after starting; see {cfg.console_log}", hint="read that log")
    return Neo4jSettings(uri=_uri(state["bolt_port"]), username=USERNAME, password=read_password(cfg), database="neo4j")


__all__ = [
    "APOC_VERSION",
    "DEFAULT_BOLT_PORT",
    "DEFAULT_HTTP_PORT",
    "NEO4J_VERSION",
    "ServerConfig",
    "ServerStatus",
    "local_settings",
    "read_password",
    "reset_server",
    "server_status",
    "start_server",
    "stop_server",
]
