"""Strict typing of config tables: each key known, each value of its field's type.

The schema is read from the ``RunConfig`` dataclasses themselves, so a field added to
``mhbp/config/model.py`` is accepted in TOML files and run headers with no change here.
"""

from __future__ import annotations

import dataclasses
import typing
from functools import cache
from typing import Any

from mhbp.config import engine_tables
from mhbp.config.fields import check_fields, dataclass_types, type_name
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
    """Key → type annotation of one section (an engine's own table under ``[engines]`` is not one)."""
    return dataclass_types(section_types()[section])


def default_values() -> dict[str, dict[str, Any]]:
    """Section → key → value of a default ``RunConfig`` (the thesis baseline)."""
    base = RunConfig()
    return {
        name: {key: getattr(getattr(base, name), key) for key in field_types(name)}
        for name in section_types()
    }


def check_section(where: str, section: str, table: Any) -> dict[str, Any]:
    """Validate one section's table; return its keys with coerced values (``[engines]`` also holds
    the engines' own tables, see :mod:`mhbp.config.engine_tables`)."""
    if section == "engines":
        return engine_tables.check_engines_section(where, section_types()[section], table)
    return check_fields(where, section, section_types()[section], table)


def check_meta(where: str, key: str, value: Any) -> str:
    """A top-level string field (description, thesis_result, experiment)."""
    if not isinstance(value, str):
        raise ConfigError(f"{where}: {key} must be a string, got {value!r} ({type_name(value)})")
    return value


def build(values: dict[str, dict[str, Any]], meta: dict[str, str], *, where: str = "config") -> RunConfig:
    """A ``RunConfig`` from complete, already checked section values and meta strings; the engines'
    tables are validated by their engines and completed (:func:`engine_tables.settings_tables`)."""
    sections = {}
    for name, cls in section_types().items():
        if name == "engines":
            scalars = {k: v for k, v in values[name].items() if k in engine_tables.SCALARS}
            sections[name] = cls(**scalars, tables=engine_tables.settings_tables(where, values[name]))
        else:
            sections[name] = cls(**values[name])
    return RunConfig(**meta, **sections)


def config_from_dict(data: dict[str, Any], *, where: str = "run header") -> RunConfig:
    """The inverse of ``RunConfig.to_dict()``, as strict as a TOML file; missing keys keep defaults."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: the config must be an object, got {type(data).__name__}")
    data = engine_tables.upgrade_header_config(data)
    values = default_values()
    meta: dict[str, str] = {}
    sections = section_types()
    for key, value in data.items():
        if key in sections:
            values[key].update(check_section(where, key, value))
        elif key in META_KEYS:
            meta[key] = check_meta(where, key, value)
        else:
            known = list(META_KEYS) + list(sections)
            raise ConfigError(f"{where}: unknown config key '{key}'{did_you_mean(key, known)}")
    return build(values, meta, where=where)
