"""The rule behind the ``neo4j`` and ``mujoco`` markers, applied to every collected test by ``conftest``.

* ``neo4j``: the test's fixture closure holds ``neo4j_settings`` (every fixture that reaches the
  shared server, ``neo4j_driver``, ``neo4j_env``, ``cleanup``…, depends on it), or its module says
  ``pytestmark = pytest.mark.neo4j`` (tests that install or start servers of their own).
* ``mujoco``: the test's module, or the module of a fixture it uses, imports MuJoCo, directly or
  through project modules (imports inside functions count; those of ``mhbp.cli`` modules do not,
  as a command group loads a command's code only when that command runs), or the module says
  ``pytestmark = pytest.mark.mujoco`` (tests that drive MuJoCo through the CLI or a child process).

Two run-time checks catch what the rule cannot see: ``conftest`` fails a test that got
``neo4j_settings`` through ``request.getfixturevalue`` without ``neo4j``, and ``tests/harness.py``
fails one that ran a simulating command (``record``, ``replay``, ``body``…) without ``mujoco``.

The import graph is read from the sources (AST), never by importing them.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("mhbp", "recorders", "projections", "tests")
NEO4J_FIXTURE = "neo4j_settings"
"""Every fixture that talks to the shared Neo4j depends on this one."""
MUJOCO = "mujoco"
COLLECTED: list = []
"""Every test collected in this session, before ``-m`` deselects any (filled by ``conftest``)."""
LAZY_PACKAGES = ("mhbp.cli",)
"""Packages whose function-level imports are not followed (one command's code, loaded when it runs)."""


@functools.cache
def project_modules() -> dict[str, Path]:
    found: dict[str, Path] = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = path.relative_to(ROOT).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join(parts)] = path
    return found


def _top_level(tree: ast.Module) -> list[ast.stmt]:
    """Statements that run on import: the module body and blocks in it, not function or class bodies."""
    out: list[ast.stmt] = []
    stack: list[ast.stmt] = list(tree.body)
    while stack:
        node = stack.pop()
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            continue
        out.append(node)
        for field in ("body", "orelse", "finalbody", "handlers"):
            stack.extend(getattr(node, field, []) or [])
    return out


@functools.cache
def imports_of(module: str) -> frozenset[str]:
    """Modules ``module`` imports (absolute names; a ``from pkg import sub`` of a submodule counts as ``pkg.sub``)."""
    path = project_modules()[module]
    tree = ast.parse(path.read_text(), filename=str(path))
    nodes = _top_level(tree) if module.startswith(LAZY_PACKAGES) else list(ast.walk(tree))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    names: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in project_modules())
    return frozenset(names)


@functools.cache
def reaches_mujoco(module: str) -> bool:
    """Whether importing ``module`` (and calling into it) can load MuJoCo, by the rule in the docstring."""
    seen: set[str] = set()
    stack = [module]
    while stack:
        name = stack.pop()
        if name == MUJOCO or name.startswith(MUJOCO + "."):
            return True
        parts = name.split(".")
        for n in range(1, len(parts) + 1):  # importing a.b.c runs a and a.b first
            prefix = ".".join(parts[:n])
            if prefix in project_modules() and prefix not in seen:
                seen.add(prefix)
                stack.extend(imports_of(prefix))
    return False



def current_test():  # noqa: ANN201 - a pytest Item, or None outside a test
    """The test running now (``PYTEST_CURRENT_TEST``), among those this session collected."""
    import os

    nodeid = os.environ.get("PYTEST_CURRENT_TEST", "").rpartition(" (")[0]
    return next((item for item in COLLECTED if item.nodeid == nodeid), None)
