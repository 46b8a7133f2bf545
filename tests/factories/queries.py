"""The Cypher statements of the tests and benchmarks (``tests/cypher/``: fixtures and probes).

They are files with parameters only, like the production ones in ``mhbp/cypher/``, and are loaded the
same way; ``mhbp/cypher/`` holds only what the application itself runs.
"""

from __future__ import annotations

from pathlib import Path

from mhbp.cypher import Queries

TEST_QUERIES = Queries(Path(__file__).resolve().parents[1] / "cypher")
