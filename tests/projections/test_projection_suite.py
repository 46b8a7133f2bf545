"""One test suite both projectors pass (graph on the real Neo4j, tables in a temp folder).

Each backend is driven through the ``Projector`` protocol and read back through the same
``counts`` / ``fingerprint`` / ``drop`` methods, over real MCAP logs written by ``LogWriter``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from mhbp.paths import REPO_ROOT
from tests.factories import synthetic as _synthetic
from projections.project import project_log
from recorders.reader import open_log

BACKENDS = [pytest.param("graph", marks=pytest.mark.neo4j), "tables"]  # graph asks for neo4j_driver at run time
N_EVENTS = 1500


def make_projector(backend: str, driver, out: Path, batch_size: int):  # noqa: ANN001, ANN201
    if backend == "graph":
        from projections.graph import GraphProjector

        return GraphProjector(driver, "neo4j", batch_size=batch_size)
    from projections.tables import TableProjector

    return TableProjector(out, batch_size=batch_size)


@pytest.fixture(params=BACKENDS)
def backend(request) -> str:  # noqa: ANN001
    return request.param


@pytest.fixture()
def make(backend, request, tmp_path, run_id):  # noqa: ANN001, ANN201
    """``make(batch_size)`` → a fresh projector of the backend; the run is dropped afterwards."""
    driver = request.getfixturevalue("neo4j_driver") if backend == "graph" else None
    made = []

    def factory(batch_size: int = 500):  # noqa: ANN202
        p = make_projector(backend, driver, tmp_path / "tables", batch_size)
        made.append(p)
        return p

    yield factory
    if made:
        made[0].drop(run_id)


@pytest.fixture()
def log(tmp_path, run_id) -> Path:
    stream = _synthetic.events(run_id, N_EVENTS, seed=11, created_rel=True, generic_sequence=True)
    return _synthetic.write_log(tmp_path / "run.mcap", stream)


def test_counts_equal_the_logs_events(make, log, run_id) -> None:
    projector = make()
    result = project_log(log, {"p": projector})
    status = open_log(log).status()
    assert result.fed == status.count and result.last_index == status.count - 1
    counts = projector.counts(run_id)
    assert counts, "the backend reports no kinds"
    for kind, n in counts.items():
        assert n == status.kinds.get(kind, 0), kind
    assert projector.position(run_id) == status.count - 1


def test_projecting_twice_changes_nothing(make, log, run_id) -> None:
    first = make()
    project_log(log, {"p": first})
    fp = first.fingerprint(run_id)
    again = project_log(log, {"p": make()})
    assert again.already_complete and again.fed == 0
    assert make().fingerprint(run_id) == fp


@pytest.mark.slow
def test_fingerprint_is_independent_of_batching(make, log, run_id) -> None:
    big = make(batch_size=10_000)
    project_log(log, {"p": big})
    fp = big.fingerprint(run_id)
    big.drop(run_id)
    assert big.counts(run_id).get("perception_recorded", 0) == 0
    live = make(batch_size=10_000)  # live mode: flush after every event
    events, _ = _read(log)
    for index, event in enumerate(events):
        live.process_event(index, event)
        if index % 3 == 0:
            live.flush()
    live.flush()
    assert live.fingerprint(run_id) == fp


def test_fingerprint_sees_a_difference(make, tmp_path, run_id) -> None:
    a = _synthetic.write_log(tmp_path / "a.mcap", _synthetic.events(run_id, 400, seed=1))
    b = _synthetic.write_log(tmp_path / "b.mcap", _synthetic.events(run_id, 400, seed=2))
    p = make()
    project_log(a, {"p": p})
    fa = p.fingerprint(run_id)
    p.drop(run_id)
    project_log(b, {"p": make()})
    assert make().fingerprint(run_id) != fa


def test_resume_after_a_partial_feed(make, log, run_id) -> None:
    events, _ = _read(log)
    clean = make()
    project_log(log, {"p": clean})
    fp = clean.fingerprint(run_id)
    clean.drop(run_id)
    partial = make(batch_size=50)
    for index, event in enumerate(events[:700]):
        partial.process_event(index, event)  # never flushed at the end: the buffer is lost
    stored = partial.position(run_id)
    assert stored is not None and stored < 699
    result = project_log(log, {"p": make(batch_size=50)})
    assert result.before["p"] == stored
    assert make().fingerprint(run_id) == fp


def test_sigkill_at_a_random_event_then_resume(make, backend, log, run_id, tmp_path) -> None:
    clean = make()
    project_log(log, {"p": clean})
    fp = clean.fingerprint(run_id)
    counts = clean.counts(run_id)
    clean.drop(run_id)
    kill_at = int(np.random.default_rng(20261213).integers(100, N_EVENTS - 400))
    child = subprocess.Popen(
        [sys.executable, "-u", "-c", "import sys; from tests.projections.test_projection_suite import _child; _child(sys.argv[1:])",
         backend, str(log), str(tmp_path / "tables")],
        cwd=REPO_ROOT, stdout=subprocess.PIPE, text=True, env=os.environ.copy(),
    )
    assert child.stdout is not None
    killed = False
    for line in child.stdout:
        if int(line) >= kill_at:
            child.send_signal(signal.SIGKILL)
            killed = True
            break
    child.wait(timeout=120)
    assert killed and child.returncode == -signal.SIGKILL
    stopped = make().position(run_id)
    assert stopped is None or stopped < N_EVENTS - 1, "the child finished before it was killed"
    result = project_log(log, {"p": make()})
    assert result.before["p"] == stopped
    after = make()
    assert after.fingerprint(run_id) == fp
    assert after.counts(run_id) == counts


def _child(argv: list[str]) -> None:
    """Subprocess body of the SIGKILL test: project with tiny batches, print each index."""
    backend, log, out = argv
    driver = None
    if backend == "graph":
        from mhbp.graphdb.connect import open_driver, resolve_settings

        driver = open_driver(resolve_settings(start_local=False))
    projector = make_projector(backend, driver, Path(out), batch_size=7)
    project_log(Path(log), {"p": projector}, on_event=lambda i, _e: print(i, flush=True))


def test_truncated_log_projects_up_to_its_last_whole_event(make, tmp_path, run_id) -> None:
    whole = _synthetic.write_log(tmp_path / "whole.mcap", _synthetic.events(run_id, 6000, seed=4))
    cut = tmp_path / "cut.mcap"
    data = whole.read_bytes()
    cut.write_bytes(data[: len(data) * 2 // 3])
    status = open_log(cut).status()
    assert not status.complete and 1 < status.count < 6000
    p = make()
    result = project_log(cut, {"p": p})
    assert result.last_index == status.count - 1
    assert p.position(run_id) == status.count - 1
    for kind, n in p.counts(run_id).items():
        assert n == status.kinds.get(kind, 0), kind


def test_unknown_schema_version_is_refused_before_writing(make, tmp_path, run_id) -> None:
    from mhbp.errors import LogVersionError

    stream = _synthetic.events(run_id, 300, seed=3)
    head = next(stream)
    newer = _synthetic.header(run_id, 3, schema_version=99)
    assert head.run_id == newer.run_id
    path = _synthetic.write_log(tmp_path / "future.mcap", iter([newer, *stream]))
    p = make()
    with pytest.raises(LogVersionError, match="schema version 99"):
        project_log(path, {"p": p})
    assert p.position(run_id) is None
    assert sum(p.counts(run_id).values()) == 0


def _read(log: Path) -> tuple[list, Counter]:
    events = list(open_log(log).events())
    return events, Counter(e.KIND for e in events)


def test_a_bad_event_late_in_the_log_is_refused_before_writing(make, tmp_path, run_id, monkeypatch) -> None:
    """A newer-version event near the end: the decode-first pass refuses the log, nothing is written."""
    import dataclasses

    from mhbp.errors import LogVersionError
    from recorders import events as ev

    @dataclasses.dataclass(frozen=True)
    class FutureFeedback(ev.FeedbackGiven):
        VERSION = 7

    events = list(_synthetic.events(run_id, 3000, seed=5))
    last = max(i for i, e in enumerate(events) if isinstance(e, ev.FeedbackGiven))
    assert last > 2500
    old = events[last]
    events[last] = FutureFeedback(**{f.name: getattr(old, f.name) for f in dataclasses.fields(old)})
    from recorders.writer import LogWriter

    path = tmp_path / "late.mcap"
    with LogWriter(path, events[0]) as writer:
        for e in events[1:-1]:
            # the writer accepts only registered types: register the future one just for its event
            monkeypatch.setitem(ev.EVENT_TYPES, ev.FeedbackGiven.KIND, type(e) if e is events[last] else ev.FeedbackGiven)
            writer.write(e)
        monkeypatch.setitem(ev.EVENT_TYPES, ev.FeedbackGiven.KIND, ev.FeedbackGiven)
        writer.close(events[-1])
    p = make(batch_size=10)
    with pytest.raises(LogVersionError, match=f"event {last}"):
        project_log(path, {"p": p})
    assert p.position(run_id) is None
    assert sum(p.counts(run_id).values()) == 0


def test_live_after_event_k_equals_offline_of_the_first_k(make, log, run_id) -> None:
    """Live mode: flushed before each decision (as the recorder does), the store after event k is
    what an offline projection of the first k events builds."""
    events, _ = _read(log)
    k = int(np.random.default_rng(5).integers(300, len(events) - 300))
    live = make(batch_size=10_000)
    for index, event in enumerate(events[: k + 1]):
        live.process_event(index, event)
        if event.KIND == "decision_made":
            live.flush()
    live.flush()
    at_k = live.fingerprint(run_id)
    live.drop(run_id)
    offline = make(batch_size=10_000)
    for index, event in enumerate(events[: k + 1]):
        offline.process_event(index, event)
    offline.flush()
    assert offline.fingerprint(run_id) == at_k
    assert offline.position(run_id) == k
