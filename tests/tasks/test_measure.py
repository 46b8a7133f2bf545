"""Time on task and time to the first success from a log's events (pure logic)."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.config.model import RunConfig, TaskSection
from mhbp.tasks.measure import EpisodeScore, episode_scores, time_on_task
from recorders.events import EpisodeStarted, RunStarted, TaskChecked

NS = 1_000_000_000


def _header(checks: int) -> RunStarted:
    config = dataclasses.replace(RunConfig(), task=TaskSection(kind="arm-over-head", episode_seconds=float(checks)))
    return RunStarted(t_ns=0, run_id="r", experiment="x", seed=0, config=config.to_dict(), body_name="atlas",
                      body_sha256="0" * 64, versions={})


def _episode(k: int, holds: list[bool], length: int) -> list:
    start = k * length * NS
    return [EpisodeStarted(start, k, "arm-over-head", k % 8, {}),
            *(TaskChecked(start + (j + 1) * NS, k, j + 1, h, 10.0 if h else 0.0) for j, h in enumerate(holds))]


def test_scores_count_held_checks_and_the_first_success() -> None:
    events = [_header(4), *_episode(0, [False, False, True, True], 4), *_episode(1, [False] * 4, 4),
              *_episode(2, [True, False, True], 4)]  # the last one is cut short
    scores = episode_scores(events)
    assert scores == [EpisodeScore(0, 0, 4, 2, 3.0), EpisodeScore(1, 4 * NS, 4, 0, None)]
    assert scores[0].time_on_task == 0.5 and scores[1].time_on_task == 0.0
    assert time_on_task(scores) == pytest.approx(0.25) and time_on_task([]) is None


def test_without_a_header_an_episode_is_complete_with_the_most_checks() -> None:
    events = [*_episode(0, [True, True], 2), *_episode(1, [True], 2)]
    assert [s.episode for s in episode_scores(events)] == [0]
    assert episode_scores([]) == []


def test_a_header_without_a_task_section_reads_the_default_twenty_checks() -> None:
    header = dataclasses.replace(_header(4), config=RunConfig().to_dict())
    assert "task" not in header.config
    events = [header, *_episode(0, [True] * 20, 20), *_episode(1, [True] * 4, 20)]
    assert [(s.episode, s.checks, s.held, s.first_success_s) for s in episode_scores(events)] == [(0, 20, 20, 1.0)]
