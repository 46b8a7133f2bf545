"""Strict typing of config tables: each key known, each value of its field's type.

The schema is read from the ``RunConfig`` dataclasses themselves, so a field added to
``mhbp/config.py`` is accepted in TOML files and run headers with no change here.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from functools import cache
from typing import Any

from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, did_you_mean

META_KEYS = ("experiment", "description", "thesis_result")
"""Top-level string fields of ``RunConfig`` that are not sections."""


@cache
def section_types() -> dict[str, type]:
    """Section name (TOML table) → its dataclass."""
    hints = typing.get_type_hints(RunConfig)
    return {f.name: hints[f.name] for f in dataclasses.fields(RunConfig) if dataclasses.is_dataclass(hints[f.name])}


@cache
def field_types(section: str) -> dict[str, Any]:
    """Key → type annotation of one section."""
    cls = section_types()[section]
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def default_values() -> dict[str, dict[str, Any]]:
    """Section → key → value of a default ``RunConfig`` (the thesis baseline)."""
    base = RunConfig()
    return {
        name: {key: getattr(getattr(base, name), key) for key in field_types(name)}
        for name in section_types()
    }


def _describe(tp: Any) -> str:
    if tp is bool:
        return "a boolean (true or false)"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        return "a string"
    if typing.get_origin(tp) is tuple:
        return f"an array of {_describe(typing.get_args(tp)[0]).split(' ', 1)[1]}s"
    return str(tp)


def _type_name(value: Any) -> str:
    return {bool: "boolean", int: "integer", float: "number", str: "string", list: "array", dict: "table"}.get(
        type(value), type(value).__name__
    )


def coerce(tp: Any, value: Any) -> Any:
    """``value`` as type ``tp`` (int → float allowed, list → tuple), or raise ``TypeError``."""
    if tp is bool:
        if isinstance(value, bool):
            return value
    elif tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not math.isfinite(value):
                raise TypeError("a finite number")
            return float(value)
    elif tp is str:
        if isinstance(value, str):
            return value
    elif typing.get_origin(tp) is tuple:
        if isinstance(value, (list, tuple)):
            inner = typing.get_args(tp)[0]
            return tuple(coerce(inner, v) for v in value)
    raise TypeError(_describe(tp))


def check_section(where: str, section: str, table: Any) -> dict[str, Any]:
    """Validate one section's table; return its keys with coerced values."""
    if not isinstance(table, dict):
        raise ConfigError(
            f"{where}: '{section}' must be a table ([{section}]), got {table!r} ({_type_name(table)})"
        )
    types = field_types(section)
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key not in types:
            raise ConfigError(
                f"{where}: [{section}] has unknown key '{key}'{did_you_mean(key, types.keys())}; "
                f"known keys: {', '.join(types)}"
            )
        try:
            out[key] = coerce(types[key], value)
        except TypeError:
            raise ConfigError(
                f"{where}: [{section}] {key} must be {_describe(types[key])}, "
                f"got {value!r} ({_type_name(value)})"
            ) from None
    return out


def check_meta(where: str, key: str, value: Any) -> str:
    """A top-level string field (description, thesis_result, experiment)."""
    if not isinstance(value, str):
        raise ConfigError(f"{where}: {key} must be a string, got {value!r} ({_type_name(value)})")
    return value


def build(values: dict[str, dict[str, Any]], meta: dict[str, str]) -> RunConfig:
    """A ``RunConfig`` from complete, already checked section values and meta strings."""
    sections = {name: cls(**values[name]) for name, cls in section_types().items()}
    return RunConfig(**meta, **sections)
