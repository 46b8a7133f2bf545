"""Payload ⇄ typed value conversion for the event types (private to ``recorders``).

``plain`` turns a (nested) frozen dataclass into JSON-ready values, refusing non-finite
floats; ``build`` checks a parsed JSON object against a dataclass's type hints and builds
it (lists become tuples, ints in float fields become floats). Both are on the hot path of
every log write and read, so per-class field lists and per-hint checkers are built once.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Callable
from typing import Any

from mhbp.errors import LogVersionError

_SCALARS = frozenset({str, int, bool, type(None)})


def plain(value: Any) -> Any:
    cls = type(value)
    if cls in _SCALARS:
        return value
    if cls is float:
        if not math.isfinite(value):
            raise ValueError(f"{value!r}")
        return value
    if cls is tuple or cls is list:
        return [plain(v) for v in value]
    if cls is dict:
        return {str(k): plain(v) for k, v in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {name: plain(getattr(value, name)) for name, _, _ in fields_of(cls)}
    if isinstance(value, (tuple, list)):
        return [plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{value!r}")
    return value


@functools.cache
def fields_of(cls: type) -> tuple[tuple[str, Any, bool], ...]:
    """``(name, type hint, required)`` of each dataclass field; cached, encoding and decoding are hot."""
    hints = typing.get_type_hints(cls)
    return tuple(
        (f.name, hints[f.name], f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)
        for f in dataclasses.fields(cls)
    )


@functools.cache
def names_of(cls: type) -> frozenset[str]:
    return frozenset(name for name, _, _ in fields_of(cls))


def build(cls: type, data: dict[str, Any], where: str) -> Any:
    fields = fields_of(cls)
    unknown = data.keys() - names_of(cls)
    if unknown:
        raise LogVersionError(f"{where}: unknown field(s) {sorted(unknown)} for {cls.__name__}")
    kwargs = {}
    for name, hint, required in fields:
        if name in data:
            kwargs[name] = _coercer(hint)(data[name], f"{where}.{name}")
        elif required:
            raise LogVersionError(f"{where}: missing field '{name}'")
    return cls(**kwargs)


def coerce(tp: Any, value: Any, where: str) -> Any:
    """Check ``value`` (parsed JSON) against type hint ``tp`` and convert it (lists → tuples …)."""
    return _coercer(tp)(value, where)


Coercer = Callable[[Any, str], Any]


@functools.cache
def _coercer(tp: Any) -> Coercer:
    """The checking/converting function for one type hint, built once per hint."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if tp is Any:
        return _same
    if origin in (typing.Union, types.UnionType):
        nullable = type(None) in args
        inner = _coercer([a for a in args if a is not type(None)][0])

        def union(value: Any, where: str) -> Any:
            return None if value is None and nullable else inner(value, where)

        return union
    if origin is tuple:
        item = _coercer(args[0])

        def as_tuple(value: Any, where: str) -> Any:
            if not isinstance(value, list):
                raise LogVersionError(f"{where}: expected a list, got {type(value).__name__}")
            return tuple(item(v, where) for v in value)

        return as_tuple
    if origin is dict:
        member = _coercer(args[1])

        def as_dict(value: Any, where: str) -> Any:
            if not isinstance(value, dict):
                raise LogVersionError(f"{where}: expected an object, got {type(value).__name__}")
            return {k: member(v, where) for k, v in value.items()}

        return as_dict
    if dataclasses.is_dataclass(tp):

        def nested(value: Any, where: str) -> Any:
            if not isinstance(value, dict):
                raise LogVersionError(f"{where}: expected an object, got {type(value).__name__}")
            return build(tp, value, where)

        return nested
    if tp is float:
        return _as_float
    if tp is int:
        return _as_int
    if tp in (str, bool):

        def exact(value: Any, where: str) -> Any:
            if not isinstance(value, tp):
                raise LogVersionError(f"{where}: expected {tp.__name__}, got {value!r}")
            return value

        return exact
    return _same


def _same(value: Any, where: str) -> Any:
    return value


def _as_float(value: Any, where: str) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise LogVersionError(f"{where}: expected a number, got {value!r}")
    return float(value)


def _as_int(value: Any, where: str) -> Any:
    if isinstance(value, bool) or not isinstance(value, int):
        raise LogVersionError(f"{where}: expected an integer, got {value!r}")
    return value
