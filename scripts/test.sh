#!/usr/bin/env bash
# Set everything up and run the tests: setup, the local Neo4j (unless NEO4J_URI names another
# server), pytest with any extra arguments (e.g. a test file or -k NAME), then stop the server if
# this script started it. Exits with pytest's code; "no tests ran" counts as a failure.
# MHBP_BOLT_PORT / MHBP_HTTP_PORT / XDG_DATA_HOME / XDG_CACHE_HOME choose the local server's ports and folders.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup.sh

started=0
stop_started() {
  if (( started )); then .venv/bin/mhbp db stop || echo "test.sh: could not stop the local Neo4j" >&2; fi
}
trap stop_started EXIT

if [[ -z ${NEO4J_URI:-} ]]; then
  if ! .venv/bin/mhbp db status >/dev/null 2>&1; then
    started=1  # set first: a start that fails half-way is cleaned up too
    .venv/bin/mhbp db start
  fi
else
  echo "test.sh: using the Neo4j at NEO4J_URI=$NEO4J_URI" >&2
fi

set +e
.venv/bin/python -m pytest "$@"
rc=$?
set -e
if (( rc == 5 )); then
  echo "test.sh: pytest collected no tests; that is a failure" >&2
  rc=1
fi
exit "$rc"
