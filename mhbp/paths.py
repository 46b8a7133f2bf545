"""Where the project's files live: the repository root and its data folders."""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
CYPHER_DIR = REPO_ROOT / "cypher"
EXPERIMENTS_DIR = REPO_ROOT / "experiments"
DATA_DIR = REPO_ROOT / "data"
LOGS_DIR = DATA_DIR / "logs"


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/mhbp``, else ``~/.cache/mhbp`` (downloads: Neo4j, APOC)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "mhbp"


def data_home() -> Path:
    """``$XDG_DATA_HOME/mhbp``, else ``~/.local/share/mhbp`` (the local server's home and data)."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "mhbp"
