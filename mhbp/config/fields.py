"""Strict typing of one table against a dataclass: each key known, each value of its field's type.

Used for the core config sections (:mod:`mhbp.config.schema`) and for each engine's own table
(:mod:`mhbp.config.engine_tables`), so both give the same one-line errors and "did you mean".
"""

from __future__ import annotations

import dataclasses
import math
import typing
from typing import Any

from mhbp.errors import ConfigError, did_you_mean

SUBTABLES = "subtables"
"""Field metadata key of a dataclass field that is not a key of its table (``EnginesSection.tables``)."""


RANGE = "range"
"""Field metadata key of a numeric field's :class:`Range`."""


@dataclasses.dataclass(frozen=True)
class Range:
    """The values a numeric setting accepts: ``low ≤ value ≤ high`` (``low < value`` when ``low_open``)."""

    low: float
    high: float
    low_open: bool = False

    def __contains__(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        return above and value <= self.high

    def __str__(self) -> str:
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}]"


def ranged(default: float, low: float, high: float, *, low_open: bool = False) -> Any:
    """A dataclass field with ``default`` whose values must lie in ``Range(low, high, low_open)``."""
    return dataclasses.field(default=default, metadata={RANGE: Range(low, high, low_open)})


def field_ranges(cls: type) -> dict[str, Range]:
    """Key → documented range of every numeric field of dataclass ``cls``."""
    return {f.name: f.metadata[RANGE] for f in dataclasses.fields(cls) if RANGE in f.metadata}


def dataclass_types(cls: type) -> dict[str, Any]:
    """Key → type annotation of the table a dataclass describes (fields marked ``SUBTABLES`` left out)."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls) if not f.metadata.get(SUBTABLES)}


def describe(tp: Any) -> str:
    if tp is bool:
        return "a boolean (true or false)"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        return "a string"
    if typing.get_origin(tp) is tuple:
        return f"an array of {describe(typing.get_args(tp)[0]).split(' ', 1)[1]}s"
    return str(tp)


def type_name(value: Any) -> str:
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
            try:
                return tuple(coerce(inner, v) for v in value)
            except TypeError:
                raise TypeError(describe(tp)) from None  # the array's type, not its element's
    raise TypeError(describe(tp))


def check_fields(where: str, label: str, cls: type, table: Any) -> dict[str, Any]:
    """Validate ``table`` (the TOML table ``[label]``) against dataclass ``cls``; its keys, coerced."""
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: '{label}' must be a table ([{label}]), got {table!r} ({type_name(table)})")
    types = dataclass_types(cls)
    ranges = field_ranges(cls)
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key not in types:
            raise ConfigError(
                f"{where}: [{label}] has unknown key '{key}'{did_you_mean(key, types.keys())}; "
                f"known keys: {', '.join(types) or 'none'}"
            )
        try:
            out[key] = coerce(types[key], value)
        except TypeError as exc:
            raise ConfigError(
                f"{where}: [{label}] {key} must be {exc}, got {value!r} ({type_name(value)})"
            ) from None
        allowed = ranges.get(key)
        if allowed is not None and out[key] not in allowed:
            raise ConfigError(f"{where}: [{label}] {key} = {value!r} is out of range: it must be in {allowed}")
    return out
