#!/usr/bin/env bash
# The main job on a fresh machine: set everything up, start the local Neo4j, then the whole
# pipeline on a short experiment — record → project → replay → report — into out/quickstart/.
# MHBP_QUICKSTART_EXPERIMENT (default experiment-09) and MHBP_QUICKSTART_SECONDS (default 20)
# choose what is recorded.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

experiment=${MHBP_QUICKSTART_EXPERIMENT:-experiment-09}
seconds=${MHBP_QUICKSTART_SECONDS:-20}
out=out/quickstart
mhbp=.venv/bin/mhbp

bash scripts/setup.sh
if [[ -z ${NEO4J_URI:-} ]]; then
  "$mhbp" db start
  "$mhbp" db status
fi
mkdir -p "$out"
rm -rf "$out/tables" "$out/report"

echo "== 1/4 record: $experiment, $seconds simulated seconds, scripted tutor, seed 0" >&2
"$mhbp" record "$experiment" --seed 0 --sim-seconds "$seconds" --tutor scripted -o "$out/$experiment.mcap" --force  # a re-run replaces it

echo "== 2/4 project: the log into the Neo4j graph (already built live: nothing to redo) and Parquet tables" >&2
"$mhbp" project "$out/$experiment.mcap" --tables "$out/tables"

echo "== 3/4 replay: re-run from the log alone and compare every event" >&2
"$mhbp" replay "$out/$experiment.mcap"

echo "== 4/4 report: this run next to the shipped logs of all eleven experiments" >&2
"$mhbp" report "$out/tables" data/logs/experiment-*.mcap -o "$out/report"

echo "quickstart: log, tables and report are in $out/ (open $out/report/report.md)." >&2
if [[ -z ${NEO4J_URI:-} ]]; then
  echo "quickstart: Neo4j keeps running for you to explore (http://127.0.0.1:${MHBP_HTTP_PORT:-7474}/browser/); stop it with '$mhbp db stop'." >&2
fi
