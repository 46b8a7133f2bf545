"""Macro-actions in the JSON form of thesis fig. 15: the one parser of a list of calls.

The JSON form is a list of calls ``{"enabled": true, "function": "function_0002", "params":
{"motor": "RArmEly", "position": {"random": "uniform", "low": -1, "high": 1}, "multiplier": 4}}``.
The thesis wrote ``"params": {"param1": …}`` and ``"action": "self.function_0002(param1, …)"``
and executed the text; here parameters are named and typed and random draws are typed specs.
Every list of calls read from outside (a macro-action file, an Action node's ``calls``) goes
through :func:`parse_calls`. The Python-source form (fig. 16) is :mod:`mhbp.actions.source`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mhbp.actions.specs import MICRO_ACTIONS, check_params, spec_of
from mhbp.errors import MhbpError, MicroActionError
from recorders.events import MicroCall

_KEYS = {"enabled", "function", "params"}


def parse_calls(
    value: Any, where: str = "macro-action", *, error: type[MhbpError] = MicroActionError, strict: bool = True
) -> tuple[MicroCall, ...]:
    """Validate the fig. 15 JSON value (already decoded) into calls; body-independent checks only.

    ``strict`` also checks each call against its micro-action's spec (known function, parameter
    names, types and bounds); ``strict=False`` checks the shape only, for calls that were checked
    when they were made (an Action node's) and that the controller checks again when it runs them.
    A problem is raised as ``error`` (a :class:`MicroActionError` unless the caller names the
    kind of input, e.g. :class:`GraphError` for an Action node), its message starting with ``where``."""
    try:
        return _parse(value, where, strict)
    except MicroActionError as exc:
        if error is MicroActionError:
            raise
        raise error(exc.message, hint=exc.hint) from None


def parse_calls_json(
    text: Any, where: str, *, error: type[MhbpError] = MicroActionError, strict: bool = True
) -> tuple[MicroCall, ...]:
    """:func:`parse_calls` of a JSON text (what an Action node's ``calls`` holds)."""
    if not isinstance(text, str):
        raise error(f"{where} must be the JSON text of a list of micro-action calls, got {text!r:.80}")
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{where} is not valid JSON ({exc})") from None
    return parse_calls(value, where, error=error, strict=strict)


def _parse(value: Any, where: str, strict: bool) -> tuple[MicroCall, ...]:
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
        if strict:
            check_params(spec_of(function, at), params, at)
        elif not isinstance(params, dict):
            raise MicroActionError(f"{at}'params' must be an object, got {type(params).__name__}")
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


def direction_of(calls: Sequence[MicroCall]) -> str:
    """``in`` when every enabled call perceives, ``out`` when none does, else ``mixed``."""
    kinds = {MICRO_ACTIONS.get(c.function).direction for c in calls if c.enabled and c.function in MICRO_ACTIONS}
    if kinds == {"in"}:
        return "in"
    if "in" in kinds:
        return "mixed"
    return "out"
