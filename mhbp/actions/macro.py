"""Macro-actions: the JSON form of thesis fig. 15 and the source form of fig. 16.

The JSON form is a list of calls ``{"enabled": true, "function": "function_0002", "params":
{"motor": "RArmEly", "position": {"random": "uniform", "low": -1, "high": 1}, "multiplier": 4}}``.
The thesis wrote ``"params": {"param1": …}`` and ``"action": "self.function_0002(param1, …)"``
and executed the text; here parameters are named and typed, random draws are typed specs, and
the Python-source form (fig. 16) is rendered for people to read only — it is never executed.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mhbp.actions.specs import MICRO_ACTIONS, check_params, is_random_spec, spec_of
from mhbp.errors import MicroActionError
from recorders.events import MicroCall

_KEYS = {"enabled", "function", "params"}


def parse_calls(value: Any, where: str = "macro-action") -> tuple[MicroCall, ...]:
    """Validate the fig. 15 JSON value (already decoded) into calls; body-independent checks only."""
    if not isinstance(value, list):
        raise MicroActionError(f"{where}: expected a JSON list of calls, got {type(value).__name__}")
    calls = []
    for index, item in enumerate(value):
        at = f"{where}, call {index}: "
        if not isinstance(item, dict):
            raise MicroActionError(f"{at}expected an object {{enabled, function, params}}, got {item!r}")
        unknown = sorted(set(item) - _KEYS)
        if unknown:
            raise MicroActionError(
                f"{at}unknown key(s) {unknown}; a call has only {sorted(_KEYS)}",
                hint="the thesis's 'action' text is never run: name the micro-action in 'function' and its parameters in 'params'"
                if "action" in unknown else None,
            )
        if "function" not in item:
            raise MicroActionError(f"{at}missing 'function' (e.g. \"function_0002\")")
        enabled = item.get("enabled", True)
        if not isinstance(enabled, bool):
            raise MicroActionError(f"{at}'enabled' must be true or false, got {enabled!r}")
        function = item["function"]
        if not isinstance(function, str):
            raise MicroActionError(f"{at}'function' must be a string, got {function!r}")
        params = item.get("params", {})
        check_params(spec_of(function, at), params, at)
        calls.append(MicroCall(function=function, params=dict(params), enabled=enabled))
    return tuple(calls)


def load_calls(path: Path) -> tuple[MicroCall, ...]:
    """Read and validate a fig. 15 JSON file."""
    try:
        value = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MicroActionError(f"macro-action file {path} does not exist") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MicroActionError(f"macro-action file {path} is not valid JSON: {exc}") from None
    return parse_calls(value, str(path))


def to_json_value(calls: Sequence[MicroCall]) -> list[dict[str, Any]]:
    """The fig. 15 JSON value of calls (what ``Action.calls`` stores, as a JSON string)."""
    return [{"enabled": c.enabled, "function": c.function, "params": dict(c.params)} for c in calls]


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


def direction_of(calls: Sequence[MicroCall]) -> str:
    """``in`` when every enabled call perceives, ``out`` when none does, else ``mixed``."""
    kinds = {MICRO_ACTIONS.get(c.function).direction for c in calls if c.enabled and c.function in MICRO_ACTIONS}
    if kinds == {"in"}:
        return "in"
    if "in" in kinds:
        return "mixed"
    return "out"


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
