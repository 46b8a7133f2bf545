"""The in-process episode memory's own parts, checked against brute force (no database)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mhbp.config.model import RunConfig
from mhbp.errors import LogError
from projections.episode_memory import EpisodeMemoryProjector, PerceptionWindow, Reading, SearchRange, SimilarReadings
from projections.episode_memory.readings import MIN_TAIL, ReadingIndex
from recorders.events import FeedbackGiven, PerceptionRecorded, RunStarted, StateCreated


def test_range_lookups_equal_brute_force_across_tail_merges() -> None:
    rng = np.random.default_rng(3)
    index = ReadingIndex()
    rows = []
    for i in range(6 * MIN_TAIL):  # several merges of the tail into the sorted part
        name = str(rng.choice(["x", "y"]))
        value = float(rng.integers(-20, 21)) / 10
        t = int(rng.integers(0, 50)) * 1000
        index.add(name, value, t, i + 1)
        rows.append((name, value, t, i + 1))
        if i % 500 == 499:
            for center, threshold in ((0.0, 0.1), (1.3, 0.0), (-2.0, 0.5)):
                ranges = [SearchRange(n, center, center - threshold - 1e-9, center + threshold + 1e-9)
                          for n in ("x", "y", "z")]
                exclude = [rows[-1][3], rows[0][3]]
                got = index.similar(ranges, threshold, exclude, 70)
                want = sorted(((t_, rid, n) for n, v, t_, rid in rows
                               if abs(v - center) <= threshold and rid not in exclude), reverse=True)[:70]
                assert got == SimilarReadings(tuple(w[1] for w in want), tuple(w[2] for w in want), tuple(w[0] for w in want))
    assert len(index) == 6 * MIN_TAIL and index.names == 2


def test_window_keeps_the_newest_in_time_then_id_order() -> None:
    window = PerceptionWindow(3)
    for rid, t in ((1, 10), (2, 30), (3, 20), (4, 30), (5, 5), (6, 25)):
        window.add(Reading(rid, f"n{rid}", float(rid), t))
    assert [r.id for r in window.newest(3)] == [4, 2, 6]
    assert [r.id for r in window.newest(1)] == [4]
    with pytest.raises(ValueError, match="holds 3"):
        window.newest(4)


def header(run_id: str = "r1", rel: str = "SEQUENCE") -> RunStarted:
    config = RunConfig()
    config = dataclasses.replace(config, graph=dataclasses.replace(config.graph, sequence_rel=rel))
    return RunStarted(t_ns=0, run_id=run_id, experiment="x", seed=0, config=config.to_dict(), body_name="none",
                      body_sha256="0" * 64, versions={})


def test_projector_contract_position_skip_and_header() -> None:
    memory = EpisodeMemoryProjector(window=5)
    with pytest.raises(LogError, match="before the run header"):
        memory.process_event(1, PerceptionRecorded(t_ns=1, perception_id=1, name="a", value=1.0))
    memory.process_event(0, header())
    memory.process_event(1, PerceptionRecorded(t_ns=1, perception_id=1, name="a", value=1.0))
    memory.process_event(1, PerceptionRecorded(t_ns=1, perception_id=1, name="a", value=1.0))  # seen: skipped
    memory.process_event(2, StateCreated(t_ns=2, state_id=2, perception_ids=(1,), values={"a": 1.0}))
    memory.process_event(3, FeedbackGiven(t_ns=3, reward_id=3, value=2.0, source="tutor"))
    assert memory.position("r1") == 3 and memory.position("other") is None
    assert memory.sizes() == {"Action": 0, "Perception": 1, "State": 1, "Reward": 1}
    paths = memory.paths([2], "SEQUENCE>", 3, 0.0, 10)
    assert [(p.node_ids, p.value, p.next_state) for p in paths] == [((2, 3), 2.0, None)]
    assert memory.paths([2], "SpecificSEQUENCE>", 3, 0.0, 10) == []
    memory.process_event(0, header("r2"))  # another run starts from nothing
    assert memory.sizes() == {"Action": 0, "Perception": 0, "State": 0, "Reward": 0}


def test_a_bad_chain_type_in_the_header_is_refused() -> None:
    bad = header()
    bad = dataclasses.replace(bad, config={**bad.config, "graph": {"sequence_rel": "NEXT"}})
    with pytest.raises(LogError, match="sequence_rel is 'NEXT'"):
        EpisodeMemoryProjector().process_event(0, bad)


def test_the_memory_package_imports_no_engine_config_or_body() -> None:
    import subprocess
    import sys

    code = ("import sys, projections.episode_memory; bad = [m for m in sys.modules if m.startswith(('mhbp.config', "
            "'mhbp.body', 'mhbp.engines', 'mujoco'))]; print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
