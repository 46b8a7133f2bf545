"""Named Cypher statements: every statement the project runs is a file ``<name>.cypher`` in a folder.

The production statements are ``mhbp/cypher/`` (:data:`QUERIES`, and :func:`load` for short); tests
and benchmarks keep theirs in ``tests/cypher/`` and ``bench/cypher/`` and load them with their
own :class:`Queries`. Statements take parameters (``$run``, ``$rows`` …); nothing is ever spliced
into their text.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from mhbp.errors import RegistryError, did_you_mean
from mhbp.paths import CYPHER_DIR


class Queries:
    """The statements of one folder, by name (the file name without ``.cypher``)."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)

    def names(self) -> list[str]:
        """All statement names in the folder."""
        return sorted(p.stem for p in self.directory.glob("*.cypher"))

    def load(self, name: str) -> str:
        """The text of statement ``name``; an unknown name gets "did you mean"."""
        return _read(self.directory, name)


@cache
def _read(directory: Path, name: str) -> str:
    path = directory / f"{name}.cypher"
    if not path.is_file():
        known = sorted(p.stem for p in directory.glob("*.cypher"))
        raise RegistryError(f"unknown Cypher statement '{name}'{did_you_mean(name, known)}; files live in {directory}")
    return path.read_text(encoding="utf-8")


QUERIES = Queries(CYPHER_DIR)
"""The production statements (``mhbp/cypher/``)."""


def names() -> list[str]:
    """All production statement names."""
    return QUERIES.names()


def load(name: str) -> str:
    """The text of production statement ``name``."""
    return QUERIES.load(name)
