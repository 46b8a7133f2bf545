"""Versions of everything that can change the bytes of a log, for the run header and replay.

Same experiment + seed + body + these versions ⇒ byte-identical log. The recorder writes
:func:`current_versions` into :class:`~recorders.events.RunStarted`; replay compares the
recorded ones with :func:`version_mismatches` and refuses a run whose bytes could differ.
"""

from __future__ import annotations

import platform
from importlib import metadata

PACKAGES: tuple[str, ...] = ("mhbp", "mujoco", "mcap", "zstandard", "numpy", "msgspec")
"""Distributions whose version changes log bytes (physics, container, compressor, RNG, JSON codec)."""
ADDED_LATER: frozenset[str] = frozenset({"msgspec"})
"""Packages that older logs do not record because their bytes did not depend on them (schema
version 1 logs were encoded with Python's ``json``): absent from a log, they are no mismatch."""

MISSING = "not installed"


def current_versions() -> dict[str, str]:
    """Name → version of Python, the byte-relevant packages and the bundled zstd library, sorted by name."""
    found = {"python": platform.python_version(), "libzstd": _libzstd()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = MISSING
    return dict(sorted(found.items()))


def version_mismatches(recorded: dict[str, str]) -> list[str]:
    """One human-readable line per version that differs between a log and this environment.

    A name only one side knows counts as a mismatch (an older or newer mHBP recorded a
    different set). The list is empty when replaying would use exactly the same versions.
    """
    current = current_versions()
    lines = []
    for name in sorted(set(recorded) | set(current)):
        if name not in recorded and name in ADDED_LATER:
            continue
        then = recorded.get(name, "not recorded")
        now = current.get(name, "not known here")
        if then != now:
            lines.append(f"{name}: the log was recorded with {then}, this environment has {now}")
    return lines


def _libzstd() -> str:
    try:
        import zstandard  # deferred: optional here, a missing package is reported, not raised
    except ImportError:
        return MISSING
    return ".".join(str(part) for part in zstandard.ZSTD_VERSION)
