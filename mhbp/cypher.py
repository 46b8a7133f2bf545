"""Named Cypher statements: every statement the project runs is a file ``cypher/<name>.cypher``.

Statements take parameters (``$run``, ``$rows`` …); nothing is ever spliced into their text.
"""

from __future__ import annotations

from functools import cache

from mhbp.errors import RegistryError, did_you_mean
from mhbp.paths import CYPHER_DIR


def names() -> list[str]:
    """All statement names shipped in ``cypher/``."""
    return sorted(p.stem for p in CYPHER_DIR.glob("*.cypher"))


@cache
def load(name: str) -> str:
    """The text of statement ``name``; an unknown name gets "did you mean"."""
    path = CYPHER_DIR / f"{name}.cypher"
    if not path.is_file():
        raise RegistryError(f"unknown Cypher statement '{name}'{did_you_mean(name, names())}; files live in {CYPHER_DIR}")
    return path.read_text(encoding="utf-8")
