"""JSON Schema (draft 2020-12) of each event type, generated from the dataclasses' type hints.

The schema of a kind is registered once in every log that holds that kind (MCAP schema
encoding ``jsonschema``), so any MCAP tool can check and display the messages without
mHBP. The output depends only on the field names and type hints (never on docstrings),
so it is byte-stable for a given version of the event types.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import types
import typing
from typing import Any

from recorders.events import EVENT_TYPES, Event

DIALECT = "https://json-schema.org/draft/2020-12/schema"


def schema_name(cls: type[Event]) -> str:
    """Name of the MCAP schema record for an event class, e.g. ``mhbp.MacroActionCreated``."""
    return f"mhbp.{cls.__name__}"


def json_schema(cls: type[Event]) -> dict[str, Any]:
    """The JSON Schema of one event message: ``"v"`` (the version, a constant) plus every field."""
    body = _object_schema(cls)
    body["properties"] = {"v": {"const": cls.VERSION}, **body["properties"]}
    body["required"] = ["v", *body["required"]]
    return {
        "$schema": DIALECT,
        "$id": f"urn:mhbp:event:{cls.KIND}:v{cls.VERSION}",
        "title": schema_name(cls),
        **body,
    }


@functools.cache
def schema_bytes(cls: type[Event]) -> bytes:
    """Canonical bytes of :func:`json_schema` (sorted keys, no spaces), as stored in the log."""
    return json.dumps(json_schema(cls), sort_keys=True, separators=(",", ":")).encode()


def all_schemas() -> dict[str, dict[str, Any]]:
    """Event kind → JSON Schema, for every registered event type."""
    return {kind: json_schema(cls) for kind, cls in sorted(EVENT_TYPES.items())}


def _object_schema(cls: type) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    properties: dict[str, Any] = {}
    required: list[str] = []
    for f in dataclasses.fields(cls):
        properties[f.name] = _type_schema(hints[f.name], f"{cls.__name__}.{f.name}")
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            required.append(f.name)
    if "t_ns" in properties:
        properties["t_ns"] = {"type": "integer", "minimum": 0}
    return {"type": "object", "properties": properties, "required": required, "additionalProperties": False}


def _type_schema(tp: Any, where: str) -> dict[str, Any]:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if tp is Any:
        return {}
    if origin in (typing.Union, types.UnionType):
        options = [_type_schema(a, where) for a in args if a is not type(None)]
        if type(None) in args:
            options.append({"type": "null"})
        return options[0] if len(options) == 1 else {"anyOf": options}
    if origin is tuple:
        if len(args) != 2 or args[1] is not Ellipsis:
            raise TypeError(f"{where}: only tuple[X, ...] is supported in events, not {tp}")
        return {"type": "array", "items": _type_schema(args[0], where)}
    if origin is dict:
        if args and args[0] is not str:
            raise TypeError(f"{where}: dict keys must be str in events, not {args[0]}")
        return {"type": "object", "additionalProperties": _type_schema(args[1], where) if args else {}}
    if dataclasses.is_dataclass(tp):
        return _object_schema(tp)
    simple = {bool: "boolean", int: "integer", float: "number", str: "string"}
    if tp in simple:
        return {"type": simple[tp]}
    raise TypeError(f"{where}: no JSON Schema for type {tp!r}")
