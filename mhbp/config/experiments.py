"""Experiment files: ``mhbp/experiments/<name>.toml`` resolved into a typed :class:`RunConfig`.

A file holds, at top level, ``extends`` (the parent experiment), optionally ``revert``,
``description`` and ``thesis_result``, and then one TOML table per config section
(``[decision]``, ``[graph]`` …) carrying only what this experiment changes.

Resolution: the parent is resolved first (recursively; ``baseline`` extends nothing and
starts from the ``RunConfig`` defaults), then this file's tables are merged over it key by
key. ``description`` and ``thesis_result`` belong to the file that sets them and are not
inherited.

``revert = "experiment-05"`` undoes an ancestor: every key that the named experiment's own
file sets goes back to the value it had just before that experiment (its parent's resolved
value), before this file's own keys apply. The thesis disables experiment 5 again before
experiment 6 this way.

``extends`` and ``revert`` take an experiment name (looked up next to the file, then in
``mhbp/experiments/``) or a path ending in ``.toml`` relative to the file.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mhbp.config import schema
from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError, did_you_mean
from mhbp.paths import EXPERIMENTS_DIR, shown

FILE_KEYS = ("extends", "revert", "description", "thesis_result")
"""Top-level keys an experiment file may hold besides the section tables."""

Values = dict[str, dict[str, Any]]


@dataclass(frozen=True)
class ExperimentInfo:
    """One experiment file as written (not resolved)."""

    name: str
    path: Path
    extends: str | None
    revert: str | None
    description: str
    thesis_result: str
    changes: dict[str, dict[str, Any]]
    """Section → key → value, exactly the keys this file sets."""


def read_experiment(path: Path) -> ExperimentInfo:
    """Parse and type-check one file, without resolving its parent."""
    where = shown(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"experiment file {where} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read experiment file {where}: {exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        at = f"{where}:{match.group(1)}:{match.group(2)}" if match else where
        raise ConfigError(f"{at}: not valid TOML: {exc}", hint="fix the syntax at that line") from None
    except RecursionError:
        raise ConfigError(f"{where}: not valid TOML: arrays or tables nested too deeply", hint="a config needs at most a few levels") from None
    sections = schema.section_types()
    changes: dict[str, dict[str, Any]] = {}
    meta: dict[str, str] = {}
    for key, value in data.items():
        if key in sections:
            changes[key] = schema.check_section(where, key, value)
        elif key in FILE_KEYS:
            meta[key] = schema.check_meta(where, key, value)
        elif key == "experiment":
            raise ConfigError(f"{where}: 'experiment' cannot be set; an experiment's name is its file name")
        else:
            known = list(FILE_KEYS) + list(sections)
            raise ConfigError(
                f"{where}: unknown top-level key '{key}'{did_you_mean(key, known)}; "
                f"known: {', '.join(FILE_KEYS)} and the tables [{'], ['.join(sections)}]"
            )
    return ExperimentInfo(
        name=path.stem,
        path=path,
        extends=meta.get("extends"),
        revert=meta.get("revert"),
        description=meta.get("description", ""),
        thesis_result=meta.get("thesis_result", ""),
        changes=changes,
    )


def _known_names(*dirs: Path) -> list[str]:
    return sorted({p.stem for d in dirs if d.is_dir() for p in d.glob("*.toml")})


def _find(ref: str, base: ExperimentInfo, key: str) -> Path:
    """The file an ``extends`` / ``revert`` value of ``base`` names."""
    if ref.endswith(".toml") or "/" in ref:
        path = (base.path.parent / ref).resolve()
        if not path.is_file():
            raise ConfigError(f"{shown(base.path)}: {key} = '{ref}': no such file {path}")
        return path
    for folder in (base.path.parent, EXPERIMENTS_DIR):
        candidate = folder / f"{ref}.toml"
        if candidate.is_file():
            return candidate.resolve()
    known = _known_names(base.path.parent, EXPERIMENTS_DIR)
    raise ConfigError(
        f"{shown(base.path)}: {key} = '{ref}' names no experiment{did_you_mean(ref, known)}; "
        f"known: {', '.join(known) or 'none'}"
    )


def _resolve(path: Path, stack: tuple[Path, ...]) -> list[tuple[ExperimentInfo, Values]]:
    """The chain from the root to ``path``: each file with the values resolved after it."""
    path = path.resolve()
    if path in stack:
        cycle = [*stack[stack.index(path):], path]
        raise ConfigError(
            "cycle in 'extends': " + " -> ".join(shown(p) for p in cycle),
            hint="make one of these files extend an experiment outside the cycle",
        )
    info = read_experiment(path)
    if info.extends is not None:
        chain = _resolve(_find(info.extends, info, "extends"), (*stack, path))
        values = copy.deepcopy(chain[-1][1])
    else:
        chain, values = [], schema.default_values()
    if info.revert is not None:
        target = _find(info.revert, info, "revert")
        position = next((i for i, (a, _) in enumerate(chain) if a.path.resolve() == target), None)
        if position is None:
            raise ConfigError(
                f"{shown(path)}: revert = '{info.revert}' is not an ancestor of {info.name}",
                hint="revert can only undo an experiment this one extends, directly or not",
            )
        before = chain[position - 1][1] if position > 0 else schema.default_values()
        for section, keys in chain[position][0].changes.items():
            for key in keys:
                if key in before[section]:
                    values[section][key] = copy.deepcopy(before[section][key])
                else:  # an engine's table the reverted experiment added
                    values[section].pop(key, None)
    for section, keys in info.changes.items():
        for key, value in keys.items():
            inherited = values[section].get(key)
            if isinstance(value, dict) and isinstance(inherited, dict):  # an engine's table: key by key
                values[section][key] = {**inherited, **value}
            else:
                values[section][key] = copy.deepcopy(value)
    return [*chain, (info, values)]


def _config(info: ExperimentInfo, values: Values) -> RunConfig:
    meta = {"experiment": info.name, "description": info.description, "thesis_result": info.thesis_result}
    return schema.build(values, meta, where=shown(info.path))


def experiment_path(name_or_path: str | Path) -> Path:
    """The file for an experiment name (in ``mhbp/experiments/``) or a path to a TOML file."""
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or text.endswith(".toml") or "/" in text:
        path = Path(text)
        if not path.is_file():
            raise ConfigError(f"experiment file {text} does not exist")
        return path.resolve()
    path = EXPERIMENTS_DIR / f"{text}.toml"
    if not path.is_file():
        known = _known_names(EXPERIMENTS_DIR)
        raise ConfigError(
            f"unknown experiment '{text}'{did_you_mean(text, known)}; known: {', '.join(known) or 'none'}",
            hint="or give a path to a .toml file",
        )
    return path.resolve()


def load_config(name_or_path: str | Path) -> RunConfig:
    """Resolve an experiment (a name like ``experiment-08`` or a path to a TOML file)."""
    info, values = _resolve(experiment_path(name_or_path), ())[-1]
    return _config(info, values)


def load_chain(name_or_path: str | Path) -> list[tuple[ExperimentInfo, RunConfig]]:
    """Every experiment from the root (``baseline``) to this one, each with its resolved config."""
    return [(info, _config(info, values)) for info, values in _resolve(experiment_path(name_or_path), ())]


def list_experiments(directory: Path = EXPERIMENTS_DIR) -> list[ExperimentInfo]:
    """The experiment files of a folder, by name (``baseline`` before ``experiment-01`` …)."""
    return [read_experiment(p) for p in sorted(directory.glob("*.toml"), key=lambda p: p.stem)]


def flatten(config: RunConfig) -> dict[str, Any]:
    """``section.key`` → value for every section field (meta strings left out)."""
    out: dict[str, Any] = {}
    for name in schema.section_types():
        section = getattr(config, name)
        for key in schema.field_types(name):
            out[f"{name}.{key}"] = getattr(section, key)
    for engine, settings in config.engines.tables:  # an engine's own table: engines.<name>.<key>
        for f in dataclasses.fields(settings):
            out[f"engines.{engine}.{f.name}"] = getattr(settings, f.name)
    return out


def config_diff(parent: RunConfig, child: RunConfig) -> list[tuple[str, Any, Any]]:
    """``(section.key, old, new)`` for every section field that differs, in config order (a key only
    one side has, an engine's table key, shows None on the other)."""
    old, new = flatten(parent), flatten(child)
    keys = [*old, *(k for k in new if k not in old)]
    return [(key, old.get(key), new.get(key)) for key in keys if old.get(key) != new.get(key)]
