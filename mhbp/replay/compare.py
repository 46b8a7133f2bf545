"""Find the first place where two event sequences differ (determinism test, ``mhbp replay``).

Events are compared by their JSON payload (``recorders.events.to_dict``), so the answer names a
field path such as ``calls[2].params.position`` and both values, never Python object ids.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from itertools import zip_longest
from typing import Any

from recorders.events import Event, to_dict

_MISSING = object()


@dataclass(frozen=True)
class Difference:
    """Where two event sequences first disagree."""

    index: int
    """Event index (position in the log; the header is 0)."""
    kind: str
    """Event kind at that index (``a``'s, or ``b``'s when ``a`` has ended)."""
    field: str
    """Dotted path to the differing value; ``kind`` when the kinds differ, ``<length>`` when one ended."""
    a: Any
    b: Any

    def describe(self) -> str:
        """One line for people: ``event 42 (micro_action_executed) field params.position: 0.1 != 0.2``."""
        return f"event {self.index} ({self.kind}) field {self.field}: {_show(self.a)} != {_show(self.b)}"


def first_difference(events_a: Iterable[Event], events_b: Iterable[Event]) -> Difference | None:
    """The first differing event of two sequences, or None when they are equal (lengths included)."""
    for index, (a, b) in enumerate(zip_longest(events_a, events_b, fillvalue=None)):
        if a is None or b is None:
            present = a if a is not None else b
            assert present is not None
            return Difference(
                index=index,
                kind=present.KIND,
                field="<length>",
                a=f"<{index} events>" if a is None else present.KIND,
                b=f"<{index} events>" if b is None else present.KIND,
            )
        if a.KIND != b.KIND:
            return Difference(index=index, kind=a.KIND, field="kind", a=a.KIND, b=b.KIND)
        if a == b:
            continue
        found = next(_diff(to_dict(a), to_dict(b), ""), None)
        if found is not None:
            path, va, vb = found
            return Difference(index=index, kind=a.KIND, field=path or "<event>", a=va, b=vb)
    return None


def _diff(a: Any, b: Any, path: str) -> Iterator[tuple[str, Any, Any]]:
    """Yield (path, a, b) for differing leaves, in a stable (sorted key, list order) order."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            sub = f"{path}.{key}" if path else str(key)
            va, vb = a.get(key, _MISSING), b.get(key, _MISSING)
            if va is _MISSING or vb is _MISSING:
                yield sub, _absent(va), _absent(vb)
            else:
                yield from _diff(va, vb, sub)
        return
    if isinstance(a, list) and isinstance(b, list):
        for i, (va, vb) in enumerate(zip_longest(a, b, fillvalue=_MISSING)):
            sub = f"{path}[{i}]"
            if va is _MISSING or vb is _MISSING:
                yield sub, _absent(va), _absent(vb)
            else:
                yield from _diff(va, vb, sub)
        return
    if type(a) is not type(b) or a != b:
        yield path, a, b


def _absent(value: Any) -> Any:
    return "<absent>" if value is _MISSING else value


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
