"""The per-run node id counter shared by every node kind (see ``recorders.events``)."""

from __future__ import annotations


class IdCounter:
    """Hands out node ids 1, 2, 3, … in creation order; deterministic by construction."""

    def __init__(self, start: int = 1) -> None:
        self._next = start

    def next(self) -> int:
        value = self._next
        self._next += 1
        return value

    @property
    def peek(self) -> int:
        """The id the next call to :meth:`next` returns."""
        return self._next


# ---------------------------------------------------------------------- run ids

RUN_ID_MAX = 128
"""Longest run id a recording accepts (``--run-id``): it names the log file and the graph key."""
KEY_MAX = 200
"""Longest run key a projection accepts: a run id plus room for the keys derived from it
(a replay's scratch key ``replay-<run id>-p<pid>``, ``<run id>-offline`` …)."""
_ID_CHARS = "letters, digits, '.', '_' and '-', starting with a letter or digit"


def run_id_problem(run_id: object, limit: int = RUN_ID_MAX) -> str | None:
    """What is wrong with ``run_id`` as a run key of at most ``limit`` characters, or None.

    The one rule for run ids: 1 to ``limit`` letters, digits, ``.``, ``_`` or ``-``, the first a
    letter or digit, so the id is safe as a file name and as a graph key."""
    if not isinstance(run_id, str) or not run_id:
        return f"it must be a non-empty string ({_ID_CHARS})"
    if len(run_id) > limit:
        return f"it has {len(run_id)} characters, at most {limit} are allowed"
    if not (run_id[0].isascii() and run_id[0].isalnum()):
        return f"it must start with a letter or digit ({_ID_CHARS})"
    bad = sorted({c for c in run_id if not (c.isascii() and (c.isalnum() or c in "._-"))})
    if bad:
        return f"it holds {''.join(bad)!r}; use only {_ID_CHARS}"
    return None
