"""The driver mHBP opens retries transient failures (deadlocks of concurrent projections) quietly;
its bounded timeouts are tested by killing a server under a recording (tests/graphdb/test_db.py)."""

from __future__ import annotations

import os
import subprocess
import sys

_RETRIED_ONCE = """
import neo4j
from mhbp.graphdb.connect import open_driver, resolve_settings

driver = open_driver(resolve_settings())
calls = []

def work(tx):
    calls.append(1)
    if len(calls) == 1:  # what a deadlock victim sees: a retryable failure of its transaction
        raise neo4j.exceptions.SessionExpired("transaction chosen as deadlock victim")
    return tx.run("RETURN 1 AS x").single()["x"]

with driver.session() as session:
    print(session.execute_write(work), len(calls))
driver.close()
"""


def test_a_retried_transaction_prints_no_driver_warning(neo4j_env: dict[str, str]) -> None:
    done = subprocess.run([sys.executable, "-c", _RETRIED_ONCE], env={**os.environ, **neo4j_env},
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["1", "2"]  # the driver did retry: two calls, one result
    assert done.stderr == "", done.stderr

