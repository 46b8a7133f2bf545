"""The ``[engines]`` section: the extra engines, their timer, and each engine's own table.

``[engines]`` holds ``extra`` (which engines run, see :mod:`mhbp.registry`) and
``interval_seconds``; every other key is an engine's own table, ``[engines.<name>]``, named by
the engine class's ``name`` and validated by its ``Config`` dataclass with the same one-line
errors and "did you mean" as the core sections. The resolved config carries a complete table
(defaults filled in) for every engine in ``extra`` that has a ``Config``, so a run header holds
all a replay needs. A table for an engine not in ``extra`` is checked and kept.

Headers written before the curiosity engine owned its table carry ``engines.curiosity_reward``;
:func:`upgrade_header_config` reads them into the present form (see ``LEGACY``).
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

from mhbp.config.fields import check_fields
from mhbp.registry import ENGINES, config_class
from mhbp.errors import ConfigError, RegistryError, did_you_mean

SCALARS = ("extra", "interval_seconds")
"""The keys of ``[engines]`` that are not an engine's table."""
LEGACY = {"curiosity_reward": ("curiosity", "reward")}
"""``[engines]`` key of old headers → (engine table, key) it moved to."""


def check_engines_section(where: str, section: type, table: Any) -> dict[str, Any]:
    """Validate ``[engines]`` as written in one file or header (``section``: its dataclass, for the
    scalars' types); each engine table is checked against its engine's ``Config`` when the engine
    is known (registered, an entry point, or named by ``extra`` in this same table); others are
    checked once the config is resolved (:func:`settings_tables`)."""
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: 'engines' must be a table ([engines]), got {table!r}")
    scalars = {k: v for k, v in table.items() if k in SCALARS or not isinstance(v, dict)}
    for key in scalars:
        if key in LEGACY:
            name, moved = LEGACY[key]
            raise ConfigError(f"{where}: [engines] {key} has moved to the engine's own table",
                              hint=f"write it as [engines.{name}] {moved} = …")
    out = check_fields(where, "engines", section, scalars)
    extra = out.get("extra", ())
    for name, values in table.items():
        if name in scalars:
            continue
        cls = _engine_for_table(where, name, extra, strict=False)
        out[name] = dict(values) if cls is None else _check_table(where, name, cls, values)
    return out


def settings_tables(where: str, values: dict[str, Any]) -> tuple[tuple[str, Any], ...]:
    """The ``tables`` of a resolved ``EnginesSection``: every given table validated by its engine's
    ``Config``, and one with the defaults for each engine of ``extra`` that has a ``Config``."""
    extra = values.get("extra", ())
    given = {k: v for k, v in values.items() if k not in SCALARS}
    out: dict[str, Any] = {}
    for spec in extra:
        cls = _engine(where, spec)
        config = config_class(cls)
        if config is not None and cls.name not in given:
            out[cls.name] = config()
    for name, table in given.items():
        if dataclasses.is_dataclass(table) and not isinstance(table, type):
            out[name] = table
            continue
        cls = _engine_for_table(where, name, extra, strict=True)
        checked = _check_table(where, name, cls, table)
        if config_class(cls) is not None:
            out[name] = config_class(cls)(**checked)
    return tuple(sorted(out.items()))


def table_values(tables: tuple[tuple[str, Any], ...]) -> dict[str, dict[str, Any]]:
    """``name → {key: value}`` of resolved engine settings (as a header writes them)."""
    return {name: dataclasses.asdict(settings) for name, settings in tables}


def upgrade_header_config(data: Any) -> Any:
    """A header's config dict in the present form: old ``[engines]`` keys (``LEGACY``) moved into
    their engine's table when that engine runs (in ``extra``), dropped when it does not (they
    changed nothing); a ``decision`` table without ``threshold_reading`` gets ``prose`` (what
    every run recorded before that key followed). A dict already in the present form is returned
    unchanged."""
    if not isinstance(data, dict):
        return data
    decision = data.get("decision")
    if isinstance(decision, dict) and "threshold_reading" not in decision:
        # headers from before decision.threshold_reading followed the prose's reading
        data = {**data, "decision": {**decision, "threshold_reading": "prose"}}
    if not isinstance(data.get("engines"), dict):
        return data
    if not any(key in data["engines"] for key in LEGACY):
        return data
    data = copy.deepcopy(data)
    engines = data["engines"]
    extra = engines.get("extra", [])
    for key, (name, moved) in LEGACY.items():
        if key not in engines:
            continue
        value = engines.pop(key)
        if isinstance(extra, list) and name in extra:
            engines.setdefault(name, {}).setdefault(moved, value)
    return data


def complete(config: Any) -> Any:
    """``config`` (a ``RunConfig``) with settings for every engine of ``engines.extra`` that has a
    ``Config`` (its defaults when the config has none): what the header must carry."""
    engines = config.engines
    values: dict[str, Any] = {"extra": engines.extra, **dict(engines.tables)}
    tables = settings_tables(f"{config.experiment} config", values)
    if tables == engines.tables:
        return config
    return dataclasses.replace(config, engines=dataclasses.replace(engines, tables=tables))


def _engine(where: str, spec: str) -> type:
    try:
        return ENGINES.get(spec)
    except RegistryError as exc:
        raise ConfigError(f"{where}: engines.extra: {exc.message}", hint=exc.hint) from None


def _engine_for_table(where: str, name: str, extra: tuple[str, ...], *, strict: bool) -> type | None:
    """The engine whose table ``[engines.<name>]`` is: one of ``extra`` with that ``name``, else a
    registered engine or entry point of that name. Unknown: an error when ``strict``, else None."""
    for spec in extra:
        cls = _engine(where, spec)
        if cls.name == name:
            return cls
    try:
        return ENGINES.get(name) if ":" not in name else None
    except RegistryError:
        if not strict:
            return None
    known = sorted({*ENGINES.names(), *(_engine(where, s).name for s in extra)})
    raise ConfigError(
        f"{where}: [engines.{name}] names no engine{did_you_mean(name, known)}; "
        f"an engine's table is named by its name: {', '.join(known)}"
    )


def _check_table(where: str, name: str, cls: type, table: Any) -> dict[str, Any]:
    config = config_class(cls)
    if config is None:
        if table:
            raise ConfigError(f"{where}: [engines.{name}] is given, but engine '{name}' has no settings",
                              hint="remove the table")
        return {}
    return check_fields(where, f"engines.{name}", config, table)
