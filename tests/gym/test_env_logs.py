"""Every environment step goes through the recording session: an environment's run is an mHBP log
that ``mhbp replay``, ``project``, ``render`` and the benchmark's measure read unchanged, and the
same seed and actions give the same bytes (real MuJoCo; ``project`` on the real Neo4j)."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
import pytest

import mhbp.gym  # noqa: F401 - registers the environments
from mhbp.benchmark.learning import score_log
from mhbp.replay.compare import first_difference
from mhbp.replay.run import preflight
from mhbp.run.inputs import LogInputSource, inputs_from_log
from mhbp.run.record import record
from mhbp.tasks.measure import episode_scores
from recorders.events import ActionChosen, FeedbackGiven, RunEnded, TaskChecked
from recorders.reader import open_log, read_events
from tests.harness import invoke


def env_run(log_dir: Path, seed: int, actions: list[int], env_id: str = "mhbp/ArmOverHead-v0", *,
            minutes: float = 1.0, to_the_end: bool = False) -> tuple[Path, float]:
    """One run: ``actions`` in order (resetting after each truncation), then — with ``to_the_end`` —
    stays until the run ends; returns its log and the rewards the environment gave."""
    env = gymnasium.make(env_id, minutes=minutes, log_dir=log_dir).unwrapped
    env.reset(seed=seed)
    total = 0.0
    queue = list(actions)
    while queue or to_the_end:
        _, reward, _, truncated, info = env.step(queue.pop(0) if queue else 0)
        total += reward
        if info["run_over"]:
            break
        if truncated:
            env.reset()
            if env.logs:  # the run ended before the next episode's first decision: a new run began
                break
    env.close()
    return env.logs[0], total


def actions(seed: int, n: int) -> list[int]:
    return [int(a) for a in np.random.default_rng(seed).integers(0, 13, n)]


def test_an_env_run_replays_through_the_cli_and_re_records_to_the_same_bytes(tmp_path: Path) -> None:
    log, _ = env_run(tmp_path, 7, actions(1, 90), "mhbp/ArmOverHeadDistractor-v0")
    events, status = read_events(log)
    assert status.ended == "interrupted" and sum(isinstance(e, ActionChosen) for e in events) == 90
    replayed = invoke("replay", str(log), "-q")
    assert replayed.code == 0, replayed.output
    assert f"all {len(events)} events equal the log's" in replayed.output
    # the logged actions are the run's only external input: re-applied, they give the log's bytes
    assert [item.action for _, item in inputs_from_log(events)] == [e.action for e in events if isinstance(e, ActionChosen)]
    header = events[0]
    config, _ = preflight(header, str(log))
    again = tmp_path / "again.mcap"
    result = record(config, header.seed, out=again, graph="none", inputs=LogInputSource.from_log(events),
                    handle_sigint=False, drive=_to_the_unanswered_decision)
    assert result.stats.ended == "interrupted"
    assert again.read_bytes() == log.read_bytes()


def _to_the_unanswered_decision(session) -> None:  # noqa: ANN001 - a Session
    """A re-recording takes the logged actions without pausing; the first decision that wants one is
    where the environment's run was closed: end it there, as the environment did."""
    while (pause := session.step()) is not None and not pause.wants_action:
        pass
    session.interrupt()


def test_same_seed_and_actions_same_bytes_another_action_differs_first_at_its_event(tmp_path: Path) -> None:
    moves = actions(2, 50)
    first, _ = env_run(tmp_path, 3, moves)
    second, _ = env_run(tmp_path, 3, moves)
    assert first.name != second.name and second.name == first.name.replace(".mcap", "-2.mcap")  # no log replaced
    assert first.read_bytes() == second.read_bytes()
    changed = [*moves[:20], (moves[20] + 1) % 13, *moves[21:]]
    other, _ = env_run(tmp_path, 3, changed)
    a, _ = read_events(first)
    b, _ = read_events(other)
    diff = first_difference(a, b)
    chosen = [i for i, e in enumerate(a) if isinstance(e, ActionChosen)]
    assert diff is not None and (diff.index, diff.kind, diff.field) == (chosen[20], "action_chosen", "action")


def test_the_benchmark_measure_scores_an_env_run_like_any_other(tmp_path: Path) -> None:
    log, rewards = env_run(tmp_path, 5, [3] * 150, minutes=1.0, to_the_end=True)  # RArmShx -0.6: the hand goes up
    events, status = read_events(log)
    assert status.ended == "completed" and isinstance(events[-1], RunEnded)
    scores = episode_scores(events)
    assert [s.episode for s in scores] == [0, 1, 2] and all(s.checks == 20 for s in scores)
    held = sum(e.holds for e in events if isinstance(e, TaskChecked))
    assert held > 30 and sum(s.held for s in scores) == held
    figures = score_log(log, "gym", 5, minutes=1, episode_seconds=20.0)
    assert figures.seed == 5 and figures.final == pytest.approx(held / 60)
    # the environment's rewards are the log's (no check before an episode's first decision holds here)
    assert rewards == sum(e.value for e in events if isinstance(e, FeedbackGiven)) == 10.0 * held


def test_project_builds_the_graph_of_an_env_run(tmp_path: Path, neo4j_settings, cleanup) -> None:  # noqa: ANN001
    log, _ = env_run(tmp_path, 9, actions(3, 40), "mhbp/Reach-v0")
    cleanup.append(open_log(log).header.run_id)
    projected = invoke("project", str(log), "--tables", str(tmp_path / "tables"), "--no-progress")
    assert projected.code == 0, projected.output
    assert ":Action" in projected.output and ":Perception" in projected.output
    assert (tmp_path / "tables" / "actions").is_dir()


def test_render_makes_a_video_of_an_env_run(tmp_path: Path) -> None:
    log, _ = env_run(tmp_path, 6, actions(4, 8))
    out = tmp_path / "run.mp4"
    rendered = invoke("render", str(log), "-o", str(out), "--to", "3", "--size", "64x48", "-q")
    assert rendered.code == 0, rendered.output
    assert out.stat().st_size > 0 and "90 frames" in rendered.output
