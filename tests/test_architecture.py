"""The layering rules of the code base, checked on the source itself (README, "Architecture").

- no import cycle among the modules of ``mhbp``, ``recorders`` and ``projections``, counting
  imports at any depth (inside functions too);
- ``recorders`` and ``projections`` import nothing from ``mhbp.config``, ``mhbp.body``,
  ``mhbp.engines`` or ``mujoco``;
- no module (tests and benchmarks included) imports a ``_private`` module of another package;
- an import inside a function says why it is deferred (``# deferred: <reason>``).
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYERED = ("mhbp", "recorders", "projections")
"""The packages whose modules form the import graph."""
EVERYWHERE = (*LAYERED, "tests", "bench", "scripts")
"""Where Python files are checked for private imports."""
BELOW = ("recorders", "projections")
FORBIDDEN_BELOW = ("mujoco", "mhbp.config", "mhbp.body", "mhbp.engines")
DEFERRED = "# deferred:"


@dataclass(frozen=True)
class Import:
    """One imported module (``from pkg import mod`` resolved to ``pkg.mod``)."""

    module: str
    line: int
    in_function: bool


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def python_files(packages: tuple[str, ...]) -> dict[str, Path]:
    """Module name → file, for every ``.py`` file under the given top-level folders."""
    files: dict[str, Path] = {}
    for package in packages:
        for path in sorted((ROOT / package).rglob("*.py")):
            if "__pycache__" not in path.parts:
                files[module_name(path)] = path
    return files


def _resolve_relative(importer: str, path: Path, level: int, module: str | None) -> str:
    package = importer if path.name == "__init__.py" else importer.rpartition(".")[0]
    for _ in range(level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{module}" if module else package


def imports_of(name: str, path: Path, known: set[str]) -> Iterator[Import]:
    """Every module ``name`` imports, at any depth; ``from pkg import x`` is ``pkg.x`` when that is a
    module, else ``pkg``."""
    tree = ast.parse(path.read_text(), filename=str(path))

    def walk(node: ast.AST, in_function: bool) -> Iterator[Import]:
        for child in ast.iter_child_nodes(node):
            inside = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    yield Import(alias.name, child.lineno, in_function)
            elif isinstance(child, ast.ImportFrom):
                base = (
                    _resolve_relative(name, path, child.level, child.module) if child.level else child.module or ""
                )
                for alias in child.names:
                    full = f"{base}.{alias.name}"
                    is_module = full in known or (ROOT / Path(*full.split("."))).with_suffix(".py").exists()
                    yield Import(full if is_module else base, child.lineno, in_function)
            yield from walk(child, inside)

    yield from walk(tree, False)


def import_graph() -> dict[str, set[str]]:
    files = python_files(LAYERED)
    known = set(files)
    return {
        name: {imp.module for imp in imports_of(name, path, known) if imp.module in known and imp.module != name}
        for name, path in files.items()
    }


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (``a → b → … → a``) through each strongly connected component (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[set[str]] = []
    counter = 0

    def connect(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component: set[str] = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(component)

    for v in sorted(graph):
        if v not in index:
            connect(v)

    found = []
    for component in components:
        start = min(component)
        # shortest way back to start inside the component (breadth first)
        previous: dict[str, str] = {}
        frontier = [start]
        done = False
        while frontier and not done:
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & component):
                    if w == start:
                        path = [v]
                        while path[-1] != start:
                            path.append(previous[path[-1]])
                        found.append([start, *reversed(path[:-1]), start])
                        done = True
                        break
                    if w not in previous:
                        previous[w] = v
                        nxt.append(w)
                if done:
                    break
            frontier = nxt
    return found


def test_no_import_cycle() -> None:
    found = cycles(import_graph())
    assert not found, "import cycles:\n" + "\n".join(" → ".join(c) for c in found)


def test_cycle_finder_finds_a_cycle() -> None:
    """The finder itself: a planted cycle is reported, a tree is not."""
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]
    assert cycles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def test_lower_layers_never_import_the_application(tmp_path: Path) -> None:
    """A fresh interpreter imports every module of ``recorders`` and ``projections`` and projects a
    shipped log into tables: none of it pulls in MuJoCo, the config, the body or the engines."""
    modules = sorted(n for n in python_files(BELOW))
    log = ROOT / "data" / "logs" / "experiment-06.mcap"
    script = (
        "import importlib, json, sys\n"
        f"for name in {modules!r}:\n"
        "    importlib.import_module(name)\n"
        "from projections.project import project_log\n"
        "from projections.tables import TableProjector\n"
        "from projections.base import parameters\n"
        "from recorders.reader import open_log\n"
        f"result = project_log({str(log)!r}, {{'tables': TableProjector({str(tmp_path)!r})}})\n"
        f"parameters(open_log({str(log)!r}).header.config)\n"
        "print(json.dumps({'fed': result.fed, 'modules': sorted(sys.modules)}))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.strip().splitlines()[-1])
    bad = sorted(m for m in out["modules"] if any(m == f or m.startswith(f + ".") for f in FORBIDDEN_BELOW))
    assert len(modules) > 10 and out["fed"] > 100
    assert not bad, f"importing recorders and projections and projecting a log loads {bad}"


def _private_owner(module: str) -> str | None:
    """The package that owns ``module`` if a part of its dotted name is private (``_x``, not ``__x__``)."""
    parts = module.split(".")
    for i, part in enumerate(parts):
        if part.startswith("_") and not part.startswith("__"):
            return ".".join(parts[:i])
    return None


def private_imports() -> list[str]:
    files = python_files(EVERYWHERE)
    known = set(files)
    bad = []
    for name, path in files.items():
        for imp in imports_of(name, path, known):
            owner = _private_owner(imp.module)
            if owner is not None and not (name == owner or name.startswith(owner + ".")):
                bad.append(f"{path.relative_to(ROOT)}:{imp.line}: {name} imports {imp.module}")
    return bad


def test_no_private_import_across_packages() -> None:
    bad = private_imports()
    assert not bad, "private modules of another package imported:\n" + "\n".join(bad)


def test_private_owner() -> None:
    assert _private_owner("recorders._format") == "recorders"
    assert _private_owner("typer._click.exceptions") == "typer"
    assert _private_owner("mhbp.cli.app") is None
    assert _private_owner("mhbp.__init__") is None


def undocumented_deferred_imports() -> list[str]:
    files = python_files(LAYERED)
    known = set(files)
    bad = []
    for name, path in files.items():
        lines = path.read_text().splitlines()
        for imp in imports_of(name, path, known):
            if not imp.in_function:
                continue
            # the reason stands on the import's line or on the comment line(s) right above it or
            # above the run of imports it belongs to
            i = imp.line - 1
            ok = DEFERRED in lines[i]
            j = i - 1
            while not ok and j >= 0:
                text = lines[j].strip()
                if text.startswith(DEFERRED) or DEFERRED in text and text.startswith(("import ", "from ")):
                    ok = True
                elif text.startswith(("import ", "from ", "#", ")")) or text.endswith(("(", ",")):
                    j -= 1
                    continue
                break
            if not ok:
                bad.append(f"{path.relative_to(ROOT)}:{imp.line}: {lines[i].strip()}")
    return sorted(set(bad))


def test_function_level_imports_say_why() -> None:
    bad = undocumented_deferred_imports()
    assert not bad, f"imports inside functions without a '{DEFERRED} <reason>' comment:\n" + "\n".join(bad)


def test_cypher_holds_only_the_applications_statements() -> None:
    """Every statement in ``mhbp/cypher/`` is one the application runs (named in ``mhbp`` or
    ``projections``); test fixtures live in ``tests/cypher/``, benchmark queries in ``bench/cypher/``."""
    from mhbp import cypher

    source = "\n".join(p.read_text() for p in python_files(LAYERED).values())
    unused = [n for n in cypher.names() if f'"{n}"' not in source and f"'{n}'" not in source]
    assert len(cypher.names()) > 20
    assert not unused, f"statements in mhbp/cypher/ that no application module runs: {unused}"


def imports_between(importers: str, imported: str, allowed: tuple[str, ...] = ()) -> list[str]:
    """``file:line: a imports b`` for each module under ``importers`` that imports one under ``imported``
    (at any depth, inside functions too), except the modules named in ``allowed``."""
    files = python_files(LAYERED)
    known = set(files)
    bad = []
    for name, path in files.items():
        if not (name == importers or name.startswith(importers + ".")) or name in allowed:
            continue
        for imp in imports_of(name, path, known):
            if imp.module == imported or imp.module.startswith(imported + "."):
                bad.append(f"{path.relative_to(ROOT)}:{imp.line}: {name} imports {imp.module}")
    return bad


def test_config_never_imports_the_engines() -> None:
    """The config names engines through :data:`mhbp.registry.ENGINES` (lazy ``module:Class`` targets);
    it never imports an engine module itself."""
    bad = imports_between("mhbp.config", "mhbp.engines")
    assert not bad, "mhbp.config imports the engines:\n" + "\n".join(bad)


def test_imports_between_finds_a_planted_import() -> None:
    """The check itself: the replay imports the run (a real edge), the ground floor imports no engine."""
    assert imports_between("mhbp.replay", "mhbp.run")
    assert not imports_between("mhbp.errors", "mhbp.engines")


def test_one_registry() -> None:
    """Named things are found through ``mhbp.registry.Registry`` only: no other module defines a
    registry class or reads entry points itself."""
    bad = []
    for name, path in python_files(LAYERED).items():
        if name == "mhbp.registry":
            continue
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef) and node.name.endswith("Registry"):
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: class {node.name}")
            if isinstance(node, ast.Attribute) and node.attr == "entry_points":
                bad.append(f"{path.relative_to(ROOT)}:{node.lineno}: reads entry points")
    assert not bad, "registries outside mhbp/registry.py:\n" + "\n".join(bad)


def test_engines_never_import_the_graph_layer() -> None:
    """Engines read only their episode memory (``EngineContext.memory``): no module in ``mhbp/engines/``
    imports ``mhbp.graphdb`` except the Neo4j backend of that memory, ``mhbp/engines/memory/neo4j.py``."""
    bad = imports_between("mhbp.engines", "mhbp.graphdb", allowed=("mhbp.engines.memory.neo4j",))
    assert not bad, "engine modules import the graph layer:\n" + "\n".join(bad)

