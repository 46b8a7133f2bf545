"""A lease on a run id in the graph, so two recordings with the same run id cannot corrupt each other.

A run id comes from experiment, seed, config and body, so the same command in two terminals (or
two jobs on one Neo4j) shares it; both would drop and rewrite the same nodes. A recording that
writes the graph therefore first takes a ``(:RunLease {run, owner, expires})`` node in one
parameterised statement (``mhbp/cypher/lease_acquire.cypher``); the second one is refused with one line.

* ``owner`` is ``host/pid/process start time/nonce``: a lease whose owner process is gone from this
  host (or was replaced by another process with the same pid) is taken over at once, so a recorder
  killed with SIGKILL does not block the next one.
* ``expires`` is on the server's clock; the holder renews it every ``RENEW_S`` seconds from a
  background thread, so an owner on another host that died frees the run id after ``TTL_S``.
* The lease is released when the recording ends (also on errors and Ctrl-C).

It is taken only where two runs could write the same graph: ``mhbp record --graph live|after``
(a recording with ``--graph none`` writes no graph; its log file is its own claim, see
:mod:`mhbp.outputs`), and by ``mhbp graph drop`` for the moment it deletes a run's graph, so a graph
that a recording is writing is never deleted under it.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import socket
import threading
from pathlib import Path
from typing import Any

import neo4j

from mhbp.cypher import load
from mhbp.errors import RunLeaseError

TTL_S = 30.0
"""A lease not renewed for this long is free (an owner on another host died)."""
RENEW_S = 10.0
"""How often the holder renews its lease."""


def _start_time(pid: int) -> str | None:
    """The start time of process ``pid`` (clock ticks after boot), or None when there is none."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[-1].split()[19]


def owner_id() -> str:
    """``host/pid/start time/nonce`` of this process and lease."""
    pid = os.getpid()
    return f"{socket.gethostname()}/{pid}/{_start_time(pid) or '?'}/{secrets.token_hex(4)}"


def owner_is_dead(owner: str) -> bool:
    """True when ``owner`` names a process of this host that no longer runs (another host: unknown, False)."""
    parts = owner.split("/")
    if len(parts) != 4 or parts[0] != socket.gethostname() or not parts[1].isdigit():
        return False
    return _start_time(int(parts[1])) != parts[2]


def describe(owner: str) -> str:
    parts = owner.split("/")
    return f"process {parts[1]} on {parts[0]}" if len(parts) == 4 else f"owner {owner!r}"


class RunLease:
    """Holds the lease on ``run_id`` while the ``with`` block runs (see the module docstring)."""

    def __init__(self, driver: Any, database: str, run_id: str, *,
                 hint: str = "wait for that recording to end, or give this one another --run-id") -> None:
        self.driver, self.database, self.run_id = driver, database, run_id
        self.hint = hint
        """The way out named when the lease is held (what the caller could do instead)."""
        self.owner = owner_id()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def _query(self, name: str, **params: Any) -> list[Any]:
        records, _, _ = self.driver.execute_query(load(name), database_=self.database, run=self.run_id, owner=self.owner, **params)
        return records

    def acquire(self) -> None:
        """Take the lease, or raise :class:`RunLeaseError` naming the live holder."""
        try:
            self.driver.execute_query(load("lease_schema"), database_=self.database)
        except neo4j.exceptions.ClientError as exc:  # a concurrent creation of the same constraint
            if "AlreadyExists" not in (exc.code or ""):
                raise
        stale = ""
        for _ in range(3):
            record = self._query("lease_acquire", ttl_ms=int(TTL_S * 1000), stale=stale)[0]
            holder = str(record["owner"])
            if holder == self.owner:
                break
            if not owner_is_dead(holder):
                raise RunLeaseError(
                    f"run {self.run_id!r} is being recorded by {describe(holder)} (its lease in the graph runs "
                    f"{max(0, int(record['left_ms'])) / 1000:.0f} s more and is renewed while it records)",
                    hint=self.hint,
                )
            stale = holder  # its process is gone: take the lease over, unless someone else just did
        else:
            raise RunLeaseError(f"run {self.run_id!r}: could not take its lease", hint="try again")
        self._thread = threading.Thread(target=self._renew, name="mhbp-run-lease", daemon=True)
        self._thread.start()

    def _renew(self) -> None:
        while not self._stop.wait(RENEW_S):
            with contextlib.suppress(Exception):  # a lost server is reported by the recording itself
                self._query("lease_renew", ttl_ms=int(TTL_S * 1000))

    def release(self) -> None:
        """Stop renewing and delete the lease (one attempt: if the server is gone, it expires by itself)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        with contextlib.suppress(Exception), self.driver.session(database=self.database) as session:
            session.run(load("lease_release"), run=self.run_id, owner=self.owner).consume()

    def __enter__(self) -> RunLease:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()
