"""The README's examples name real commands: every `mhbp …` it shows answers `--help`,
and the quick start is exactly the two scripts that exist."""

from __future__ import annotations

import re

import pytest

from tests.harness import invoke
from mhbp.paths import REPO_ROOT

README = (REPO_ROOT / "README.md").read_text(encoding="utf-8")


def _command_paths() -> list[tuple[str, ...]]:
    """Leading words (command and subcommand) of every `mhbp …` the README shows."""
    texts = re.findall(r"`(mhbp [^`]+)`", README)
    texts += [line for block in re.findall(r"```bash\n(.*?)```", README, re.S) for line in block.splitlines()]
    paths: set[tuple[str, ...]] = set()
    for text in texts:
        match = re.search(r"(?:\.venv/bin/)?mhbp ((?:[a-z][a-z-]*)(?: [a-z][a-z-]*)?)", text)
        if match:
            words = tuple(match.group(1).split())
            paths.add(words)
    return sorted(paths)


PATHS = _command_paths()


def test_the_readme_shows_the_main_commands() -> None:
    shown = {p[0] for p in PATHS}
    assert {"record", "project", "replay", "report", "tutor", "db", "experiments"} <= shown


@pytest.mark.parametrize("words", PATHS, ids=" ".join)
def test_every_command_the_readme_shows_exists(words: tuple[str, ...]) -> None:
    result = invoke(*words, "--help")
    if result.code != 0 and len(words) == 2:
        # the second word was an argument (e.g. `mhbp record experiment-08`): the command itself must exist
        result = invoke(words[0], "--help")
    assert result.code == 0, (words, result.output)
    assert "Usage" in result.output


def test_quick_start_is_two_commands_that_exist() -> None:
    block = README.split("## Quick start", 1)[1].split("```bash\n", 1)[1].split("```", 1)[0]
    commands = [line.split("#")[0].strip() for line in block.splitlines() if line.strip()]
    assert commands == ["bash scripts/quickstart.sh", "bash scripts/test.sh"]
    for command in commands:
        assert (REPO_ROOT / command.split()[1]).is_file()
    ci = (REPO_ROOT / ".ci" / "run").read_text()
    assert "bash scripts/test.sh" in ci
