#!/usr/bin/env bash
# Set up mHBP on this machine; safe to run again (it only does what is missing):
#   1. Debian packages: Java 17+ and Maven (to fetch and run Neo4j), libosmesa6 (offscreen MuJoCo
#      rendering). As root they are installed; otherwise the command to install them is printed.
#   2. .venv with Python >= 3.11, and this package installed editable with the exact pins of
#      constraints.txt.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

say() { echo "setup: $*" >&2; }

java_major() {  # major version of the java on PATH, 0 if none
  local line
  line=$(java -version 2>&1 | head -n 1) || { echo 0; return; }
  if [[ $line =~ version\ \"1\.([0-9]+) ]]; then echo "${BASH_REMATCH[1]}"
  elif [[ $line =~ version\ \"([0-9]+) ]]; then echo "${BASH_REMATCH[1]}"
  else echo 0; fi
}

# --- 1. system packages -------------------------------------------------------------------
need=()
if ! command -v java >/dev/null 2>&1 || (( $(java_major) < 17 )); then need+=(openjdk-17-jre-headless); fi
command -v mvn >/dev/null 2>&1 || need+=(maven)
if command -v dpkg-query >/dev/null 2>&1; then
  dpkg-query -W -f='${Status}' libosmesa6 2>/dev/null | grep -q "install ok installed" || need+=(libosmesa6)
fi
if (( ${#need[@]} )); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null 2>&1; then
    say "installing Debian packages: ${need[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
  else
    say "please install these packages, then run this script again: sudo apt-get install ${need[*]}"
  fi
fi

# --- 2. Python environment ----------------------------------------------------------------
python_ok() { "$1" -c 'import sys; sys.exit(sys.version_info < (3, 11))' >/dev/null 2>&1; }
if [[ ! -x .venv/bin/python ]]; then
  py=""
  for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null 2>&1 && python_ok "$candidate"; then py=$candidate; break; fi
  done
  if [[ -z $py ]]; then say "mHBP needs Python 3.11 or newer; none was found on PATH"; exit 1; fi
  say "creating .venv with $($py --version)"
  "$py" -m venv .venv
fi
if ! python_ok .venv/bin/python; then
  say ".venv has $(.venv/bin/python --version 2>&1), but mHBP needs Python 3.11 or newer: delete .venv and run this again"
  exit 1
fi

# Reinstall only when the package's metadata or pins changed since the last successful setup.
stamp=.venv/.mhbp-setup
want=$(cat pyproject.toml constraints.txt | sha256sum | cut -d' ' -f1)
if [[ ! -f $stamp || $(cat "$stamp") != "$want" ]] || ! .venv/bin/python -c 'import mhbp' >/dev/null 2>&1; then
  say "installing mhbp and its pinned dependencies into .venv"
  .venv/bin/python -m pip install -q -c constraints.txt -e ".[test]"
  echo "$want" > "$stamp"
fi
say "ready ($(.venv/bin/python --version), mhbp $(.venv/bin/python -c "import mhbp; print(mhbp.__version__)"))"
