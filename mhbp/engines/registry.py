"""Where engines are found, Gymnasium-style: by registered name, by entry point, or by ``"module:Class"``.

An engine is named in a config (``[engines] extra = [...]``) in one of three ways:

- a registered name: the built-ins (``babbling``, ``brainstorm``, ``understanding``, ``decision``,
  ``curiosity``, ``graph``, the learners ``qtable`` and ``mfec``, the benchmark's ``oracle`` and
  ``random-walk``) are registered here by name, each
  pointing at its ``"module:Class"``, and imported only when asked for; :meth:`EngineRegistry.register`
  adds more at run time;
- an entry point of the group ``mhbp.engines`` in an installed distribution's metadata
  (``[project.entry-points."mhbp.engines"] my-engine = "my_pkg.engine:MyEngine"``);
- ``"package.module:Class"``: the module is imported and the class taken from it.

Whatever the way, the object found must be an engine class: a class with a string ``name`` (which
also names its config table ``[engines.<name>]``). An engine with settings carries them as
``Config``, a small frozen dataclass whose fields (with defaults) are the keys of its table;
:mod:`mhbp.config.schema` validates the table against it with the core config's one-line errors.

A name in a log's header is looked up the same way when the log is replayed: only engine
classes are ever built from it, nothing in a log is evaluated.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import re
import sys
from typing import Any

from mhbp.errors import RegistryError, did_you_mean

GROUP = "mhbp.engines"
"""The entry-point group third-party distributions register engines under."""

_SPEC = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")

BUILTINS = {
    "babbling": "mhbp.engines.babbling:BabblingEngine",
    "brainstorm": "mhbp.engines.brainstorm:BrainstormEngine",
    "understanding": "mhbp.engines.understanding:UnderstandingEngine",
    "decision": "mhbp.engines.decision:DecisionEngine",
    "curiosity": "mhbp.engines.curiosity:CuriosityEngine",
    "graph": "mhbp.engines.graph:GraphEngine",
    "qtable": "mhbp.engines.learners.qtable:QTableEngine",
    "mfec": "mhbp.engines.learners.mfec:MfecEngine",
    "oracle": "mhbp.engines.oracle:OracleEngine",
    "random-walk": "mhbp.engines.random_walk:RandomWalkEngine",
}
"""The engines that ship with mHBP, by name."""


class EngineRegistry:
    """Engine classes by name; a name not registered is ``module:Class`` when it has a ``:``, else an entry point."""

    def __init__(self, builtins: dict[str, str]) -> None:
        self._targets: dict[str, Any] = dict(builtins)
        """name → engine class, or its ``"module:Class"`` until first asked for."""

    def register(self, name: str, target: Any) -> Any:
        """Register an engine class (or its ``"module:Class"``) under ``name``; a name is registered once."""
        if name in self._targets:
            raise RegistryError(f"engine '{name}' is registered twice")
        self._targets[name] = target
        return target

    def __contains__(self, name: object) -> bool:
        return name in self._targets

    def names(self) -> list[str]:
        """Registered names (built-ins and :meth:`register`), without entry points."""
        return sorted(self._targets)

    def get(self, spec: str) -> type:
        """The engine class ``spec`` names (a registered name, ``module:Class`` or an entry point)."""
        if not isinstance(spec, str) or not spec:
            raise RegistryError(f"an engine is named by a non-empty string, got {spec!r}")
        if spec in self._targets:
            target = self._targets[spec]
            if isinstance(target, str):
                target = self._targets[spec] = load_spec(target, where=f"engine '{spec}'")
            return check_engine_class(target, spec)
        if ":" in spec:  # an entry point's name has no ':', so its metadata need not be read
            return check_engine_class(load_spec(spec, where=f"engine '{spec}'"), spec)
        points = entry_points()
        if spec in points:
            try:
                loaded = points[spec].load()
            except (ImportError, AttributeError) as exc:
                raise RegistryError(
                    f"engine '{spec}': its entry point {points[spec].value!r} (group {GROUP}) does not load: {exc}",
                    hint="reinstall the distribution that provides it",
                ) from None
            return check_engine_class(loaded, spec)
        known = sorted({*self._targets, *points})
        raise RegistryError(
            f"unknown engine '{spec}'{did_you_mean(spec, known)}; known: {', '.join(known)}",
            hint="or name an engine class as 'package.module:Class'",
        )


def entry_points() -> dict[str, importlib.metadata.EntryPoint]:
    """The installed engines of the entry-point group ``mhbp.engines``, by name (first one wins)."""
    found: dict[str, importlib.metadata.EntryPoint] = {}
    for point in importlib.metadata.entry_points(group=GROUP):
        found.setdefault(point.name, point)
    return found


def load_spec(spec: str, *, where: str) -> Any:
    """The object ``"package.module:Attr"`` names (the module is imported)."""
    if not _SPEC.match(spec):
        raise RegistryError(f"{where}: {spec!r} is not of the form 'package.module:Class'")
    module_name, _, attr = spec.partition(":")
    if module_name.partition(".")[0] in sys.stdlib_module_names:
        raise RegistryError(f"{where}: '{module_name}' is a standard-library module, not an engine's",
                            hint="name the engine's own module, e.g. my_pkg.engine:MyEngine")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise RegistryError(f"{where}: cannot import module '{module_name}': {exc}",
                            hint="check the name and that the package is importable (installed or on sys.path)") from None
    try:
        return getattr(module, attr)
    except AttributeError:
        known = [n for n in vars(module) if not n.startswith("_") and isinstance(getattr(module, n), type)]
        raise RegistryError(f"{where}: module '{module_name}' has no '{attr}'{did_you_mean(attr, known)}") from None


def check_engine_class(obj: Any, spec: str) -> type:
    """``obj`` if it is an engine class (a class with a string ``name`` and, if any, a dataclass ``Config``)."""
    if not isinstance(obj, type) or not isinstance(getattr(obj, "name", None), str) or not obj.name:
        raise RegistryError(f"engine '{spec}' names {obj!r}, which is not an engine class (a class with a string 'name')")
    config = getattr(obj, "Config", None)
    if config is not None and not (isinstance(config, type) and dataclasses.is_dataclass(config)):
        raise RegistryError(f"engine '{spec}': its Config must be a dataclass, got {config!r}")
    return obj


def config_class(engine: type) -> type | None:
    """The engine's settings dataclass (``Engine.Config``), or None when it has no settings."""
    return getattr(engine, "Config", None)


ENGINES = EngineRegistry(BUILTINS)
"""Every engine by name. Adding the thesis's "Engine X" is one module and one name here (or an entry point)."""
