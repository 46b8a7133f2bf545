"""The architecture page's package table is true to the tree (docs/ARCHITECTURE.md)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "ARCHITECTURE.md"
TOP = ("mhbp", "recorders", "projections")
MODULE = re.compile(r"^_?[a-z][a-z0-9_]*$")


def table(text: str) -> dict[str, set[str]]:
    """``{package folder: the bare lowercase names in backticks on its row}``."""
    rows: dict[str, set[str]] = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 2 or not cells[0].startswith("`"):
            continue
        package = cells[0].strip("`").rstrip("/")
        rows[package] = {n for n in re.findall(r"`([^`]+)`", cells[1]) if MODULE.match(n)}
    return rows


def tree(root: Path) -> dict[str, set[str]]:
    """``{package folder: its modules and sub-packages}`` for every package under TOP."""
    packages: dict[str, set[str]] = {}
    for top in TOP:
        for init in sorted((root / top).rglob("__init__.py")):
            folder = init.parent
            if any(part.startswith(".") or part == "__pycache__" for part in folder.relative_to(root).parts):
                continue
            names = {p.stem for p in folder.glob("*.py") if p.name != "__init__.py"}
            names |= {p.name for p in folder.iterdir() if (p / "__init__.py").is_file()}
            packages[folder.relative_to(root).as_posix()] = names
    return packages


def check(rows: dict[str, set[str]], packages: dict[str, set[str]]) -> list[str]:
    problems = [f"package {p}/ is not in the table" for p in sorted(set(packages) - set(rows))]
    problems += [f"the table names {p}/, which is not a package" for p in sorted(set(rows) - set(packages))]
    for package in sorted(set(rows) & set(packages)):
        sub = {s for s in packages[package] if f"{package}/{s}" in packages}
        for name in sorted(packages[package] - sub - rows[package]):
            problems.append(f"{package}/{name}.py is not named on the row of {package}/")
        for name in sorted(rows[package] - packages[package]):
            problems.append(f"the row of {package}/ names `{name}`, which is not a module there")
    return problems


def test_the_package_table_names_every_package_and_module() -> None:
    problems = check(table(PAGE.read_text(encoding="utf-8")), tree(ROOT))
    assert problems == [], "docs/ARCHITECTURE.md:\n" + "\n".join(problems)


def test_the_check_finds_a_missing_module_and_a_stale_name(tmp_path: Path) -> None:
    pkg = tmp_path / "mhbp" / "things"
    pkg.mkdir(parents=True)
    for f in ("mhbp/__init__.py", "mhbp/things/__init__.py", "mhbp/things/kept.py", "mhbp/things/new.py"):
        (tmp_path / f).write_text("")
    for top in ("recorders", "projections"):
        (tmp_path / top).mkdir()
    rows = table("| `mhbp/` | ground |\n| `mhbp/things/` | `kept` · `gone` · `RunConfig` |\n")
    assert check(rows, tree(tmp_path)) == [
        "mhbp/things/new.py is not named on the row of mhbp/things/",
        "the row of mhbp/things/ names `gone`, which is not a module there",
    ]


def test_no_page_links_a_file_that_is_not_in_the_repository() -> None:
    missing = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")), ROOT / "BENCHMARKS.md", ROOT / "LEARNING.md"]:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            if "://" in target or target.startswith("mailto:"):
                continue
            if not (page.parent / target).exists():
                missing.append(f"{page.relative_to(ROOT)} links {target}")
    assert missing == []
