"""The source form of a macro-action (thesis fig. 16), rendered for people to read, never executed.

It depends only on the event types and the micro-action specs (for the parameter order), so the
projections can store it next to the fig. 15 JSON without importing the body or the config.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from mhbp.actions.specs import MICRO_ACTIONS, is_random_spec
from recorders.events import MicroCall


def render_source(calls: Sequence[MicroCall]) -> str:
    """The fig. 16 source form, for reading: one assignment per parameter, then the call.

    A disabled call is rendered commented out. The text is never executed.
    """
    lines: list[str] = []
    for call in calls:
        spec = MICRO_ACTIONS.get(call.function) if call.function in MICRO_ACTIONS else None
        order = [p.name for p in spec.params] if spec else []
        names = [n for n in order if n in call.params] + sorted(k for k in call.params if k not in order)
        block = [f"{name} = {_literal(call.params[name])}" for name in names]
        block.append(f"self.{call.function}({', '.join(names)})")
        if call.enabled:
            lines.extend(block)
        else:
            lines.append("# disabled:")
            lines.extend(f"# {line}" for line in block)
    return "\n".join(lines) + ("\n" if lines else "")


def _literal(value: Any) -> str:
    if is_random_spec(value):
        return f"random.uniform({_literal(value.get('low'))}, {_literal(value.get('high'))})"
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, float):
        return repr(value)
    return json.dumps(value, sort_keys=True) if isinstance(value, (dict, list)) else repr(value)
