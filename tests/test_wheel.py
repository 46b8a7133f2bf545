"""A built wheel works anywhere: installed into a fresh venv outside the checkout, run from an
empty folder, it finds its experiments, body and Cypher statements (package data) and records and
replays a run with no Neo4j anywhere (``NEO4J_URI`` points at a closed port)."""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from tests import harness

pytestmark = [pytest.mark.mujoco, pytest.mark.slow]
ROOT = Path(__file__).resolve().parents[1]


def _pip(python: Path, *args: str) -> None:
    done = subprocess.run([str(python), "-m", "pip", "--disable-pip-version-check", "-q", *args],
                          capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, f"pip {' '.join(args)} failed:\n{done.stdout}\n{done.stderr}"


@pytest.fixture(scope="module")
def installed() -> Path:
    """The ``mhbp`` console script of a wheel built from this checkout and installed (with the pinned
    dependencies) into a venv in a temporary folder."""
    with tempfile.TemporaryDirectory(prefix="mhbp-wheel-") as tmp:
        wheels, venv = Path(tmp) / "wheels", Path(tmp) / "venv"
        _pip(Path(sys.executable), "wheel", "--no-deps", "-w", str(wheels), str(ROOT))
        (wheel,) = wheels.glob("mhbp-*.whl")
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
        _pip(venv / "bin" / "python", "install", "-c", str(ROOT / "constraints.txt"), str(wheel))
        yield venv / "bin" / "mhbp"


@pytest.mark.timeout(1500)
def test_the_wheel_records_and_replays_from_an_empty_folder(installed: Path, tmp_path: Path) -> None:
    where = subprocess.run([str(installed.with_name("python")), "-c", "import mhbp.paths as p; print(p.PACKAGE_DIR, p.REPO_ROOT)"],
                           capture_output=True, text=True, cwd=tmp_path, check=True).stdout.split()
    assert not Path(where[0]).is_relative_to(ROOT) and where[1] == "None", where

    listed = harness.console("experiments", script=installed, cwd=tmp_path)
    assert listed.code == 0, listed.err
    assert "experiment-08" in listed.out and "baseline" in listed.out

    recorded = harness.console("record", "experiment-08", "--sim-seconds", "5", "--graph", "none", "-o", "run.mcap",
                               script=installed, cwd=tmp_path, timeout=600)
    assert recorded.code == 0, recorded.err
    assert (tmp_path / "run.mcap").is_file() and not (tmp_path / "run.mcap.partial").exists()

    replayed = harness.console("replay", "run.mcap", "--quiet", script=installed, cwd=tmp_path, timeout=600)
    assert replayed.code == 0, replayed.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]

    missing = harness.console("replay", "experiment-08", script=installed, cwd=tmp_path)
    assert missing.code != 0 and "shipped logs" in missing.err, missing.err
