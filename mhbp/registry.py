"""Things found by name, Gymnasium-style: one :class:`Registry` for every kind of named thing.

A registry maps a name to an object, or to the ``"package.module:Attr"`` that names it; such a
target is imported only when the name is first asked for, so registering costs no import and a
module that only checks names (the config) never imports what they name. A registry may also
look names up in an entry-point group of the installed distributions' metadata, and take a
``"package.module:Attr"`` given in place of a name. An unknown name gets "did you mean …".

:data:`ENGINES` is the engines' registry (the thesis's "Engine X" is one module and one line in
:data:`ENGINE_BUILTINS`, or an entry point of the group ``mhbp.engines``):

- a registered name: the built-ins (``babbling``, ``brainstorm``, ``understanding``, ``decision``,
  ``curiosity``, ``graph``, the learners ``qtable`` and ``mfec``, the benchmark's ``oracle`` and
  ``random-walk``, and ``gym``, ``ppo``, ``dqn``, driven from outside through :mod:`mhbp.gym`), each
  pointing at its ``"module:Class"``; :meth:`Registry.register` adds more;
- an entry point of the group ``mhbp.engines``
  (``[project.entry-points."mhbp.engines"] my-engine = "my_pkg.engine:MyEngine"``);
- ``"package.module:Class"``: the module is imported and the class taken from it.

Whatever the way, the object found must be an engine class: a class with a string ``name`` (which
also names its config table ``[engines.<name>]``). An engine with settings carries them as
``Config``, a small frozen dataclass whose fields (with defaults) are the keys of its table. A name
in a log's header is looked up the same way when the log is replayed: only engine classes are ever
built from it, nothing in a log is evaluated.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
import re
import sys
from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar

from mhbp.errors import RegistryError, did_you_mean

T = TypeVar("T")

_SPEC = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")


class Registry(Generic[T]):
    """Objects found by name (see the module docstring).

    ``group``: an entry-point group searched for names not registered; ``specs``: a name with a
    ``:`` is a ``"package.module:Attr"`` to import; ``check(obj, name)``: what a found object must
    pass (it returns the object or raises :class:`~mhbp.errors.RegistryError`)."""

    def __init__(self, what: str, *, targets: dict[str, Any] | None = None, group: str | None = None,
                 specs: bool = False, check: Callable[[Any, str], T] | None = None, hint: str | None = None) -> None:
        self.what = what
        self.group = group
        self._specs = specs
        self._check = check
        self._hint = hint
        self._items: dict[str, Any] = dict(targets or {})
        """name → object, or the ``"module:Attr"`` naming it until first asked for (a registered string
        is always such a target)."""

    def register(self, name: str, item: Any) -> Any:
        """Register ``item`` (or the ``"module:Attr"`` naming it) under ``name``; a name is registered once."""
        if name in self._items:
            raise RegistryError(f"{self.what} '{name}' is registered twice")
        self._items[name] = item
        return item

    def get(self, name: str) -> T:
        """The object ``name`` names: registered, then ``module:Attr`` (with ``specs``), then an entry point."""
        if not isinstance(name, str) or not name:
            raise RegistryError(f"an {self.what} is named by a non-empty string, got {name!r}" if self.what[0] in "aeiou"
                                else f"a {self.what} is named by a non-empty string, got {name!r}")
        where = f"{self.what} '{name}'"
        if name in self._items:
            item = self._items[name]
            if isinstance(item, str):  # a registered target is imported when first asked for
                item = self._items[name] = load_spec(item, where=where)
            return self._checked(item, name)
        if self._specs and ":" in name:  # an entry point's name has no ':', so no metadata is read
            return self._checked(load_spec(name, where=where), name)
        points = entry_points(self.group) if self.group else {}
        if name in points:
            try:
                loaded = points[name].load()
            except (ImportError, AttributeError) as exc:
                raise RegistryError(
                    f"{where}: its entry point {points[name].value!r} (group {self.group}) does not load: {exc}",
                    hint="reinstall the distribution that provides it",
                ) from None
            return self._checked(loaded, name)
        known = sorted({*self._items, *points})
        raise RegistryError(
            f"unknown {self.what} '{name}'{did_you_mean(name, known)}; known: {', '.join(known) or 'none'}",
            hint=self._hint,
        )

    def _checked(self, item: Any, name: str) -> T:
        return self._check(item, name) if self._check is not None else item

    def names(self) -> list[str]:
        """Registered names, without entry points."""
        return sorted(self._items)

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())


def entry_points(group: str) -> dict[str, importlib.metadata.EntryPoint]:
    """The entry points of ``group`` in the installed distributions, by name (first one wins)."""
    found: dict[str, importlib.metadata.EntryPoint] = {}
    for point in importlib.metadata.entry_points(group=group):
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


# ---------------------------------------------------------------------------- engines

ENGINE_GROUP = "mhbp.engines"
"""The entry-point group third-party distributions register engines under."""

ENGINE_BUILTINS = {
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
    "gym": "mhbp.gym.engine:GymEngine",
    "ppo": "mhbp.gym.engine:PpoEngine",
    "dqn": "mhbp.gym.engine:DqnEngine",
}
"""The engines that ship with mHBP, by name (imported only when asked for)."""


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


ENGINES: Registry[type] = Registry(
    "engine", targets=ENGINE_BUILTINS, group=ENGINE_GROUP, specs=True, check=check_engine_class,
    hint="or name an engine class as 'package.module:Class'",
)
"""Every engine by name (see the module docstring)."""
