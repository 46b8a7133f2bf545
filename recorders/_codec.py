"""Event ⇄ JSON bytes with msgspec (private to ``recorders``).

msgspec encodes the frozen event dataclasses directly (fields and dict keys in sorted order,
shortest round-trip floats such as ``2e-7``) and decodes straight into them, checking every type
hint in C (lists become tuples, integers in float fields become floats, a bool is not an int).
What msgspec does not check is left to :mod:`recorders.events` (``check_bounds``), which runs the
precise Python walk only for a payload that could break a bound: msgspec writes NaN and
infinity as ``null``, so an encoded event with a ``null`` gets :func:`float_sum` (a non-finite
float shows as a non-finite sum), and :func:`suspect` flags the bytes that could hide a long
string, a huge integer, an infinite literal or deep nesting.

``plain`` turns an event into JSON-ready values (the slow path, and what ``to_dict`` returns);
``fields_of`` lists a dataclass's fields once.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from collections.abc import Callable
from typing import Any

import msgspec

from mhbp.errors import LogVersionError

_SCALARS = frozenset({str, int, bool, type(None)})
_ENCODER = msgspec.json.Encoder(order="sorted")
_ZEROS = bytes.maketrans(b"123456789", b"000000000")
_RISKY = (b"0" * 19, b"e000", b"E000", b"e+000", b"E+000")
"""With every digit turned into ``0``: nineteen digits in a row (the shortest run that can leave
the int64 range), or a positive three-digit exponent (how a literal reads as infinity: ``1e999``)."""


ENCODER = _ENCODER
"""The encoder of :func:`encode_fields` (the log writer encodes into its chunk with ``encode_into``)."""


def encode_fields(event: Any) -> bytes:
    """The event's fields as one JSON object, keys sorted (no version key)."""
    return _ENCODER.encode(event)


@functools.cache
def none_fields(cls: type) -> tuple[str, ...]:
    """The top-level fields of ``cls`` that may hold None (a None there is written as ``null``)."""
    out = []
    for name, hint, _ in fields_of(cls):
        origin = typing.get_origin(hint)
        if hint is Any or (origin in (typing.Union, types.UnionType) and type(None) in typing.get_args(hint)):
            out.append(name)
    return tuple(out)


@functools.cache
def _decoder(cls: type) -> msgspec.json.Decoder:
    return msgspec.json.Decoder(type=cls)


def decode_as(cls: type, data: bytes) -> Any:
    """Bytes → ``cls``, types checked; unknown keys (the version key among them) are ignored.

    Raises :class:`msgspec.DecodeError` for bytes that are not JSON (the caller classifies it),
    :class:`LogVersionError` for JSON that does not fit the type hints."""
    try:
        return _decoder(cls).decode(data)
    except msgspec.ValidationError as exc:
        raise LogVersionError(f"{exc}") from None


def convert(cls: type, data: dict[str, Any], where: str) -> Any:
    """Parsed JSON → ``cls``, types checked as in :func:`decode_as`."""
    try:
        return msgspec.convert(data, cls)
    except msgspec.ValidationError as exc:
        raise LogVersionError(f"{where}: {exc}") from None


def suspect(data: bytes, max_string: int, max_depth: int) -> bool:
    """Could these bytes hold a string longer than ``max_string``, an integer outside int64, a
    number that reads as infinity or nesting deeper than ``max_depth``? (Necessary conditions,
    all checked at C speed; only a suspect payload is walked in Python.)"""
    if len(data) > max_string or data.count(b"[") + data.count(b"{") > max_depth:
        return True
    zeros = data.translate(_ZEROS)
    return _RISKY[0] in zeros or (b"000" in zeros and (_RISKY[1] in zeros or _RISKY[2] in zeros
                                                        or _RISKY[3] in zeros or _RISKY[4] in zeros))


def float_sum(value: Any) -> float:
    """Sum of every float in an event (NaN or ±inf if any is non-finite; a finite sum can still
    overflow to inf, which only sends the caller to the precise check)."""
    return _summer(type(value))(value)


def _any_floats(value: Any) -> float:
    """Sum of the floats inside an ``Any``-typed value (nested lists and dicts), iteratively."""
    acc = 0.0
    stack = [value]
    while stack:
        v = stack.pop()
        cls = type(v)
        if cls is float:
            acc += v
        elif cls is dict:
            stack.extend(v.values())
        elif cls is list or cls is tuple:
            stack.extend(v)
    return acc


@functools.cache
def _summer(cls: type) -> Callable[[Any], float]:
    parts = [(name, _part(hint)) for name, hint, _ in fields_of(cls)]
    parts = [(name, fn) for name, fn in parts if fn is not None]

    def total(value: Any) -> float:
        acc = 0.0
        for name, fn in parts:
            acc += fn(getattr(value, name))
        return acc

    return total


def _part(hint: Any) -> Callable[[Any], float] | None:
    """How one field adds to :func:`float_sum` (None: it holds no float)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is float:
        return lambda v: v
    if hint is Any:
        return _any_floats
    if origin in (typing.Union, types.UnionType):
        inner = _part([a for a in args if a is not type(None)][0])
        if inner is None:
            return None
        return lambda v: 0.0 if v is None else inner(v)
    if origin is tuple:
        item = args[0]
        if item is float:
            return lambda v: math.fsum(v) if v else 0.0
        inner = _part(item)
        if inner is None:
            return None
        return lambda v: sum(inner(x) for x in v)
    if origin is dict:
        member = args[1] if args else Any
        if member is float:
            return lambda v: sum(v.values()) if v else 0.0
        inner = _part(member)
        if inner is None:
            return None
        return lambda v: sum(inner(x) for x in v.values())
    if dataclasses.is_dataclass(hint):
        return _summer(hint)
    return None


def static_depth(cls: type) -> int | None:
    """How deeply a value of ``cls`` can nest arrays and objects in JSON, from its type hints alone
    (the event itself counts as one); None when that is unbounded (an ``Any`` or a recursive type)."""
    return _depth(cls, frozenset())


def _depth(hint: Any, seen: frozenset[type]) -> int | None:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any or hint in seen:
        return None
    if origin in (typing.Union, types.UnionType):
        depths = [_depth(a, seen) for a in args]
        return None if None in depths else max(depths)
    if origin in (tuple, list, dict) or hint in (tuple, list, dict):
        items = args[1:] if origin is dict else args
        if not items:
            return None  # a bare container: anything inside
        depths = [_depth(a, seen) for a in items if a is not Ellipsis]
        return None if None in depths else 1 + max(depths, default=0)
    if dataclasses.is_dataclass(hint):
        depths = [_depth(h, seen | {hint}) for _, h, _ in fields_of(hint)]
        return None if None in depths else 1 + max(depths, default=0)
    return 0


def plain(value: Any) -> Any:
    """JSON-ready values of an event (nested dataclasses become dicts); refuses non-finite floats."""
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
