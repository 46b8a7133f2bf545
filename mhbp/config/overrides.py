"""``--set section.key=value`` on the command line: dotted config keys, typed like a TOML file.

A value is read as a TOML value when it is one (``0.5``, ``3``, ``true``, ``"text"``,
``["RArmShx", "RArmElx"]``) and as a plain string otherwise (``out``), then checked against the
field's type by the same code that checks experiment files, so an unknown key or a wrong type
is the config's one-line error with its "did you mean".
"""

from __future__ import annotations

import dataclasses
import tomllib
from collections.abc import Iterable, Sequence
from typing import Any

from mhbp.config import schema
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, did_you_mean

Assignment = tuple[str, Any]
"""``("section.key", coerced value)``."""


def check_key(key: str, where: str = "--set") -> tuple[str, str]:
    """``(section, field)`` of a dotted key, or a :class:`ConfigError` naming the closest known key."""
    sections = schema.section_types()
    section, dot, name = key.partition(".")
    if not dot or not section or not name or "." in name:
        raise ConfigError(
            f"{where} {key!r}: a config key is 'section.key'{did_you_mean(key, _all_keys())}",
            hint="e.g. --set decision.similarity_threshold=0.2; sections: " + ", ".join(sections),
        )
    if section not in sections:
        raise ConfigError(
            f"{where} {key}: no config section '{section}'{did_you_mean(section, list(sections))}; "
            f"sections: {', '.join(sections)}"
        )
    known = schema.field_types(section)
    if name not in known:
        raise ConfigError(
            f"{where} {key}: [{section}] has no key '{name}'{did_you_mean(name, list(known))}; "
            f"known keys: {', '.join(known)}"
        )
    return section, name


def _all_keys() -> list[str]:
    return [f"{s}.{k}" for s in schema.section_types() for k in schema.field_types(s)]


def parse_value(text: str) -> Any:
    """A TOML value when ``text`` is one, else ``text`` itself as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def coerce_value(key: str, raw: Any, where: str = "--set") -> Any:
    """``raw`` checked and coerced to the type of config field ``key``."""
    section, name = check_key(key, where)
    return schema.check_section(f"{where} {key}={_show(raw)}", section, {name: raw})[name]


def _show(value: Any) -> str:
    return value if isinstance(value, str) else repr(value)


def split_values(text: str) -> list[str]:
    """``"a,b,[1, 2],'x,y'"`` → ``["a", "b", "[1, 2]", "'x,y'"]``: commas outside brackets and quotes."""
    parts, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    parts.append(text[start:])
    return [p.strip() for p in parts]


def parse_set(option: str, where: str = "--set", *, many: bool = True) -> tuple[str, list[Any]]:
    """``"key=v1,v2"`` → ``(key, [coerced v1, coerced v2])``; ``many=False`` allows one value only."""
    key, eq, values = option.partition("=")
    key = key.strip()
    if not eq or not key:
        raise ConfigError(f"{where} {option!r} is not KEY=VALUE", hint="e.g. --set decision.max_hops=3")
    check_key(key, where)
    texts = split_values(values) if many else [values.strip()]
    if any(t == "" for t in texts):
        raise ConfigError(f"{where} {option!r}: an empty value", hint="give one value, or several separated by commas")
    coerced = [coerce_value(key, parse_value(t), where) for t in texts]
    seen: list[Any] = []
    for text, value in zip(texts, coerced):
        if value in seen:
            raise ConfigError(f"{where} {key}: the value {text} is given twice (tasks would be identical)")
        seen.append(value)
    return key, coerced


def parse_sets(options: Sequence[str], where: str = "--set", *, many: bool = True) -> list[tuple[str, list[Any]]]:
    """Every ``--set`` option parsed; a key given twice is refused."""
    out: list[tuple[str, list[Any]]] = []
    for option in options:
        key, values = parse_set(option, where, many=many)
        if any(k == key for k, _ in out):
            raise ConfigError(f"{where} {key} is given twice", hint="list all its values in one option: KEY=V1,V2")
        out.append((key, values))
    return out


def apply(config: RunConfig, assignments: Iterable[Assignment]) -> RunConfig:
    """``config`` with each ``(section.key, value)`` replaced (values already coerced)."""
    for key, value in assignments:
        section, name = check_key(key)
        config = dataclasses.replace(config, **{section: dataclasses.replace(getattr(config, section), **{name: value})})
    return config
