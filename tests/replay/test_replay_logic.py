"""Pure logic of replay (no Neo4j, no MuJoCo): the checking sink, the renaming projector, the summary, name resolution."""

from __future__ import annotations

import pytest

from mhbp.replay.sink import CheckingSink, Diverged
from projections.project import RenamingProjector
from mhbp.replay.summary import summarize
from mhbp.errors import ConfigError
from mhbp.replay.shipped import SHIPPED, select
from recorders.events import (
    DecisionMade,
    FeedbackGiven,
    MicroActionExecuted,
    PerceptionRecorded,
    RunStarted,
)

HEADER = RunStarted(t_ns=0, run_id="r1", experiment="x", seed=1, config={}, body_name="b", body_sha256="0" * 64, versions={})


def _perception(t: int, pid: int, value: float) -> PerceptionRecorded:
    return PerceptionRecorded(t_ns=t, perception_id=pid, name="RArmShx", value=value)


def test_sink_numbers_like_the_writer_and_stops_at_the_first_difference() -> None:
    logged = [HEADER, _perception(1, 1, 0.5), _perception(2, 2, 0.25)]
    sink = CheckingSink(logged)
    assert sink.write(_perception(1, 1, 0.5)) == 1
    with pytest.raises(Diverged) as info:
        sink.write(_perception(2, 2, 0.2500001))
    d = info.value.difference
    assert (d.index, d.kind, d.field, d.a, d.b) == (2, "perception_recorded", "value", 0.25, 0.2500001)
    assert sink.events == [logged[1]]


def test_sink_ignores_events_past_a_truncated_end() -> None:
    logged = [HEADER, _perception(1, 1, 0.5)]
    sink = CheckingSink(logged)
    sink.write(_perception(1, 1, 0.5))
    assert sink.write(_perception(9, 7, 3.0)) == 2
    assert sink.count == 3 and sink.events == [logged[1]]


def test_sink_reports_another_kind() -> None:
    sink = CheckingSink([HEADER, _perception(1, 1, 0.5)])
    with pytest.raises(Diverged) as info:
        sink.write(FeedbackGiven(t_ns=1, reward_id=1, value=1.0, source="tutor"))
    assert (info.value.difference.index, info.value.difference.field) == (1, "kind")


class _Recorder:
    def __init__(self) -> None:
        self.seen: list = []
        self.flushes = 0

    def process_event(self, index, event) -> None:
        self.seen.append((index, event))

    def flush(self) -> None:
        self.flushes += 1


def test_renaming_projector_renames_only_the_header() -> None:
    inner = _Recorder()
    proj = RenamingProjector(inner, "replay-r1")
    p = _perception(1, 1, 0.5)
    proj.process_event(0, HEADER)
    proj.process_event(1, p)
    proj.flush()
    assert inner.seen[0][1].run_id == "replay-r1" and inner.seen[0][1].seed == HEADER.seed
    assert inner.seen[1] == (1, p) and inner.flushes == 1
    assert HEADER.run_id == "r1", "the agent's own header is left as logged"


def test_summary_counts_outcomes_similar_states_paths_rewards_pain() -> None:
    def decision(t: int, outcome: str, similar: tuple[int, ...], best: float | None) -> DecisionMade:
        return DecisionMade(t_ns=t, cycle=t, state_id=t, similar_states=similar, candidates=(), chosen=None,
                            best_value=best, outcome=outcome, reason="r")

    events = [
        HEADER,
        decision(1, "perceive", (), None),
        decision(2, "decide", (3, 4), 2.5),
        decision(3, "brainstorm", (5,), -3.0),
        FeedbackGiven(t_ns=3, reward_id=9, value=-0.5, source="pain"),
        FeedbackGiven(t_ns=4, reward_id=10, value=10.0, source="tutor"),
        MicroActionExecuted(t_ns=4, action_id=1, index=0, function="function_0002", params={}, direction="out", pain=True),
        MicroActionExecuted(t_ns=5, action_id=1, index=1, function="function_0002", params={}, direction="out", pain=True),
    ]
    s = summarize(events)
    assert s.cycles == 3 and s.outcomes == {"perceive": 1, "decide": 1, "brainstorm": 1}
    assert (s.similar_total, s.similar_max, s.cycles_with_similar) == (3, 2, 2)
    assert s.best_values == [2.5, -3.0]
    assert s.reward_sum == 9.5 and s.pain_felt == 2 and s.end_ns == 5
    text = "\n".join(s.lines())
    assert "decided 1; brainstormed 1; babbled 0; perceived 1" in text
    assert "max +2.500" in text and "2 clipped move(s), 1 recorded as penalties" in text


def test_ship_selection() -> None:
    assert select(None) == list(SHIPPED)
    assert select(["experiment-08", "baseline"]) == ["baseline", "experiment-08"]
    with pytest.raises(ConfigError, match="did you mean 'experiment-11'"):
        select(["experiment-111"])


def test_scratch_namespace_is_private_to_the_replaying_process() -> None:
    """Two replays of one log in two processes never share a scratch graph."""
    import subprocess
    import sys

    from mhbp.replay.run import scratch_run_id

    here = scratch_run_id("experiment-08-s1-abc")
    other = subprocess.run(
        [sys.executable, "-c", "from mhbp.replay.run import scratch_run_id; print(scratch_run_id('experiment-08-s1-abc'))"],
        capture_output=True, text=True, check=True,
    ).stdout.strip()
    assert here.startswith("replay-experiment-08-s1-abc") and other.startswith("replay-experiment-08-s1-abc")
    assert here != other
    assert here == scratch_run_id("experiment-08-s1-abc")
