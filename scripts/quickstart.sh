#!/usr/bin/env bash
# The main job on a fresh machine: set everything up, start the local Neo4j and show its status.
# (Later steps of the pipeline — record, project, replay, report — are added here as they land.)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup.sh
.venv/bin/mhbp db start
.venv/bin/mhbp db status
echo "quickstart: Neo4j keeps running; stop it with '.venv/bin/mhbp db stop'." >&2
