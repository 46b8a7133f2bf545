"""Where mHBP's files live.

What the CLI reads ships inside the package and is found with :mod:`importlib.resources`, so an
installed wheel works from any folder: the Cypher statements (``mhbp/cypher/``), the experiment
configs (``mhbp/experiments/``), the Atlas body (``mhbp/body/atlas.xml``) and the Foxglove layout
(``mhbp/view/foxglove-layout.json``). The shipped logs and golden dumps are part of the
repository only (``data/logs/``, ``data/golden/``): :data:`REPO_ROOT` is the checkout the package
runs from, None for an installed wheel.
"""

from __future__ import annotations

import os
import stat
from importlib.resources import files
from pathlib import Path


def _package_dir(package: str) -> Path:
    """The folder of ``package`` (a file-system install: wheels and checkouts alike)."""
    return Path(str(files(package)))


PACKAGE_DIR = _package_dir("mhbp")
CYPHER_DIR = PACKAGE_DIR / "cypher"
EXPERIMENTS_DIR = PACKAGE_DIR / "experiments"
BODIES_DIR = PACKAGE_DIR / "body"
FOXGLOVE_LAYOUT = PACKAGE_DIR / "view" / "foxglove-layout.json"


def _checkout() -> Path | None:
    """The repository root when the package runs from a checkout (editable install), else None."""
    root = PACKAGE_DIR.parent
    return root if (root / "pyproject.toml").is_file() and (root / "data").is_dir() else None


REPO_ROOT: Path | None = _checkout()
"""The repository checkout, None when mHBP is installed from a wheel."""
DATA_DIR = (REPO_ROOT or PACKAGE_DIR.parent) / "data"
"""The repository's ``data/`` (shipped logs and golden dumps); absent in a wheel install."""
LOGS_DIR = DATA_DIR / "logs"
SHIPPED_LOGS_NOTE = "the shipped logs live in the repository's data/logs (git clone the mHBP repository to use them)"
"""What to say when a command needs the shipped logs and this install has none."""


def shown(path: Path) -> str:
    """A path as a user reads it: relative to the checkout when inside it, else as given."""
    if REPO_ROOT is not None:
        try:
            return str(Path(path).resolve().relative_to(REPO_ROOT))
        except ValueError:
            pass
    return str(path)


def cache_dir() -> Path:
    """``$XDG_CACHE_HOME/mhbp``, else ``~/.cache/mhbp`` (downloads: Neo4j, APOC)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "mhbp"


def data_home() -> Path:
    """``$XDG_DATA_HOME/mhbp``, else ``~/.local/share/mhbp`` (the local server's home and data)."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "mhbp"


_SPECIAL = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


def special_kind(mode: int) -> str | None:
    """What a file of ``mode`` (``st_mode``) is in words when it is not a regular file ("a directory",
    "a FIFO (named pipe)", "a character device" …); None for a regular file."""
    if stat.S_ISREG(mode):
        return None
    return next((name for test, name in _SPECIAL if test(mode)), "not a regular file")


def file_kind(path: Path) -> str | None:
    """What is at ``path`` in words, following symlinks: ``"a regular file"``, or :func:`special_kind`'s
    words; None when nothing is there (or it cannot be looked at)."""
    try:
        mode = Path(path).stat().st_mode
    except OSError:
        return None
    return special_kind(mode) or "a regular file"
