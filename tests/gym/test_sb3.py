"""The deep-RL agents ``ppo`` and ``dqn``: Stable-Baselines3 trained through the environment, one
run and one log each, deterministic, replayable, and runnable as benchmark agents (real MuJoCo,
real SB3 and torch on the CPU, no Neo4j).

Needs the optional extra (``pip install -c constraints.txt -e '.[rl]'``, or ``MHBP_RL=1 bash
scripts/setup.sh``): without it this module is skipped — a skip that pytest's ``-ra`` summary shows
with its reason, never a pass."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3", reason="the optional extra mhbp[rl] is not installed "
                    "(pip install -c constraints.txt -e '.[rl]'): the Stable-Baselines3 smoke runs did not run")

from mhbp.gym.config import env_config  # noqa: E402 - after the skip
from mhbp.run.record import record  # noqa: E402
from recorders.events import ActionChosen, MacroActionCreated  # noqa: E402
from recorders.reader import read_events  # noqa: E402
from tests.harness import invoke  # noqa: E402

pytestmark = pytest.mark.slow

SMALL = {"ppo": {"n_steps": 64, "batch_size": 32}, "dqn": {"learning_starts": 50, "target_update_interval": 100}}
"""Settings that make a two-minute run (about 230 decisions) update the policy several times."""


@pytest.mark.parametrize("algorithm", ["ppo", "dqn"])
def test_sb3_trains_through_the_environment_deterministically_and_its_log_replays(algorithm: str, tmp_path: Path) -> None:
    config = env_config("arm-over-head", 2, algorithm, SMALL[algorithm])
    first = record(config, 4, out=tmp_path / "a.mcap", graph="none", handle_sigint=False)
    assert first.completed
    events, _ = read_events(first.path)
    chosen = [e for e in events if isinstance(e, ActionChosen)]
    assert len(chosen) > 200 and {e.engine for e in chosen} == {algorithm}
    assert len({e.action for e in chosen}) > 3  # the policy explores the action set
    macros = [e for e in events if isinstance(e, MacroActionCreated)]
    assert {m.engine for m in macros} == {algorithm}
    second = record(config, 4, out=tmp_path / "b.mcap", graph="none", handle_sigint=False)
    assert second.path.read_bytes() == first.path.read_bytes(), "two trainings with the same seed differ"
    replayed = invoke("replay", str(first.path), "-q")
    assert replayed.code == 0, replayed.output
    assert f"all {len(events)} events equal the log's" in replayed.output


def test_ppo_and_dqn_are_benchmark_agents(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    result = invoke("benchmark", "learning", "--agents", "ppo,dqn", "--seeds", "0", "--minutes", "1", "-o", str(out), "-q")
    assert result.code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["agents"]) == {"ppo", "dqn"}
    assert all(summary["agents"][a]["per_seed"][0]["episodes"] == 3 for a in ("ppo", "dqn"))
