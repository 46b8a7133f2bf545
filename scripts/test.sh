#!/usr/bin/env bash
# Set everything up and run the tests: setup, the local Neo4j (unless NEO4J_URI names another
# server), pytest with any extra arguments (e.g. a test file or -k NAME), then stop the server if
# this script started it. Exits with pytest's code; "no tests ran" counts as a failure.
# With a marker expression that leaves out every Neo4j test (e.g. -m "not neo4j"), no server is
# started and NEO4J_URI points at a closed port, so a test that still reaches Neo4j fails loudly.
# MHBP_BOLT_PORT / MHBP_HTTP_PORT / XDG_DATA_HOME / XDG_CACHE_HOME choose the local server's ports and folders.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup.sh

# Whether the -m expression excludes the neo4j marker: "not neo4j" in it and no "or" that could let one back in.
excludes_neo4j() {
  local expr="" prev="" not_neo4j='(^|[[:space:](])not[[:space:]]+neo4j($|[[:space:])])' or='(^|[[:space:])])or($|[[:space:](])'
  for arg in "$@"; do
    if [[ $prev == -m ]]; then expr=$arg; elif [[ $arg == -m?* ]]; then expr=${arg#-m}; fi
    prev=$arg
  done
  [[ $expr =~ $not_neo4j && ! $expr =~ $or ]]
}

started=0
stop_started() {
  if (( started )); then .venv/bin/mhbp db stop || echo "test.sh: could not stop the local Neo4j" >&2; fi
}
trap stop_started EXIT

if excludes_neo4j "$@"; then
  NEO4J_URI="bolt://127.0.0.1:$(.venv/bin/python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  export NEO4J_URI
  echo "test.sh: the marker expression leaves out the neo4j tests; no Neo4j (NEO4J_URI=$NEO4J_URI answers nothing)" >&2
elif [[ -z ${NEO4J_URI:-} ]]; then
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
