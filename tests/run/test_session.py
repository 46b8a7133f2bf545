"""The run wiring (``mhbp.run.session``): observers watch a real run (real MuJoCo, real Neo4j)
without changing a byte of its log; the same wiring records and replays."""

from __future__ import annotations

import pytest

from mhbp.replay.run import replay
from mhbp.run.record import record, resolve_config
from recorders.events import RunEnded, RunStarted
from recorders.reader import read_events


class _Watcher:
    """Keeps every event it is shown and counts physics steps with their simulation times."""

    def __init__(self) -> None:
        self.events: list[tuple[int, object]] = []
        self.steps: list[int] = []

    def on_event(self, index: int, event: object) -> None:
        self.events.append((index, event))

    def on_physics_step(self, controller) -> None:
        self.steps.append(controller.time_ns)


class _EventsOnly:
    def __init__(self) -> None:
        self.kinds: list[str] = []

    def on_event(self, index: int, event) -> None:
        self.kinds.append(event.KIND)


def test_observers_see_every_event_and_step_and_change_nothing(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("experiment-05", sim_seconds=3, tutor="scripted")
    db = neo4j_settings.database
    plain, watched = tmp_path / "plain.mcap", tmp_path / "watched.mcap"
    record(config, 4, out=plain, driver=neo4j_driver, database=db, run_id=run_id, handle_sigint=False)
    watcher = _Watcher()
    result = record(config, 4, out=watched, driver=neo4j_driver, database=db, run_id=run_id,
                    handle_sigint=False, observers=[watcher])
    cleanup.append(run_id)
    assert watched.read_bytes() == plain.read_bytes(), "observing a run changed its log"
    events, _ = read_events(watched)
    assert [index for index, _ in watcher.events] == list(range(len(events)))
    assert [event for _, event in watcher.events] == events
    assert isinstance(watcher.events[0][1], RunStarted) and isinstance(watcher.events[-1][1], RunEnded)
    dt_ns = round(config.run.timestep * 1e9)
    assert watcher.steps == [dt_ns * (i + 1) for i in range(len(watcher.steps))], "one call per physics step, in order"
    assert watcher.steps[-1] == result.stats.sim_ns == events[-1].t_ns


def test_replay_runs_the_same_session_with_observers(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    out = tmp_path / "run.mcap"
    db = neo4j_settings.database
    record(resolve_config("baseline", sim_seconds=2, tutor="scripted"), 2, out=out, driver=neo4j_driver,
           database=db, run_id=run_id, handle_sigint=False)
    cleanup.append(run_id)
    events, _ = read_events(out)
    watcher = _EventsOnly()
    result = replay(out, driver=neo4j_driver, database=db, observers=[watcher])
    assert result.ok and result.compared == len(events)
    assert watcher.kinds == [e.KIND for e in events]


def test_an_observer_without_hooks_is_refused(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=1, tutor="scripted")
    with pytest.raises(TypeError, match="neither on_event"):
        record(config, 1, out=tmp_path / "x.mcap", driver=neo4j_driver, database=neo4j_settings.database,
               run_id=run_id, handle_sigint=False, observers=[object()])
    assert not list(tmp_path.iterdir())


class _CountingReader:
    """A reader in front of the graph's: answers the same, counts the engines' queries by name."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.calls: dict[str, int] = {}

    def query(self, name: str, **params):
        self.calls[name] = self.calls.get(name, 0) + 1
        return self.inner.query(name, **params)

    def __getattr__(self, attr: str):
        return getattr(self.inner, attr)


def test_a_graph_sink_factory_replaces_the_default_sink_in_record_and_replay(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    import dataclasses

    from mhbp.run.graph_sink import graph_sink

    made: list[tuple[str, str | None, _CountingReader]] = []

    def counting(driver, database, rid, *, key=None):
        sink = graph_sink(driver, database, rid, key=key)
        reader = _CountingReader(sink.reader)
        made.append((rid, key, reader))
        return dataclasses.replace(sink, reader=reader)

    # the neo4j episode memory, so the engines read the graph through the factory's reader
    config = resolve_config("experiment-08", sim_seconds=3, tutor="scripted", memory="neo4j")
    db = neo4j_settings.database
    plain, counted = tmp_path / "plain.mcap", tmp_path / "counted.mcap"
    record(config, 5, out=plain, driver=neo4j_driver, database=db, run_id=run_id, handle_sigint=False)
    record(config, 5, out=counted, driver=neo4j_driver, database=db, run_id=run_id, handle_sigint=False, graph_sink=counting)
    cleanup.append(run_id)
    assert counted.read_bytes() == plain.read_bytes()
    assert [(rid, key) for rid, key, _ in made] == [(run_id, None)]
    assert made[0][2].calls, "the engines read the run's memory through the factory's reader"
    result = replay(counted, driver=neo4j_driver, database=db, graph_sink=counting, memory="neo4j")
    assert result.ok
    assert made[1][0] == run_id and made[1][1].startswith(f"replay-{run_id}-p")
    assert made[1][2].calls == made[0][2].calls, "the replay asks the same questions"
