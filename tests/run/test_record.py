"""``mhbp record`` end to end: real MuJoCo, real Neo4j, real MCAP files (short runs)."""

from __future__ import annotations

import dataclasses
import os
import signal
from collections import Counter
from pathlib import Path

import pytest

from mhbp.run.header import run_id_for
from mhbp.run.record import partial_path, record, resolve_config
from projections.project import project_events_as
from projections.fingerprint import graph_fingerprint
from recorders.events import DecisionMade, FeedbackGiven, MacroActionCreated, MicroActionExecuted, RunEnded
from recorders.reader import read_events



def _record(config, seed, out: Path, driver, settings, cleanup, **kw):
    """Record under a fresh run id (``kw['run_id']``), so tests never share a graph."""
    result = record(config, seed, out=out, driver=driver, database=settings.database, **kw)
    cleanup.append(result.header.run_id)
    return result


def test_baseline_every_engine_acted(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=30, tutor="scripted")
    # the baseline's scripted tutor has no task (experiment 11 brings one): give it the hand task
    config = dataclasses.replace(config, tutor=dataclasses.replace(config.tutor, task="right_hand_above_head"))
    out = tmp_path / "baseline.mcap"
    result = _record(config, 1, out, neo4j_driver, neo4j_settings, cleanup, run_id=run_id)
    assert result.completed and out.is_file() and not partial_path(out).exists()
    events, status = read_events(out)
    assert status.complete and isinstance(events[-1], RunEnded) and events[-1].reason == "completed"
    engines = Counter(e.engine for e in events if isinstance(e, MacroActionCreated))
    assert engines["babbling"] > 0 and engines["brainstorm"] > 0
    assert any(isinstance(e, FeedbackGiven) for e in events), "the Understanding Engine gave feedback"
    assert sum(isinstance(e, DecisionMade) for e in events) >= 25, "a Decision cycle every simulated second"
    assert result.stats.engines_acted() >= {"babbling", "brainstorm", "understanding", "decision"}
    assert result.stats.events == len(events)
    assert events[-1].t_ns >= 30 * 10**9
    times = [e.t_ns for e in events]
    assert times == sorted(times)
    assert result.header.run_id == run_id
    derived = run_id_for(config, 1, result.header.body_sha256)
    assert derived.startswith("baseline-s1-") and derived == run_id_for(config, 1, result.header.body_sha256)
    assert derived != run_id_for(config, 2, result.header.body_sha256)
    assert derived != run_id_for(resolve_config("baseline", sim_seconds=31), 1, result.header.body_sha256)
    assert derived != run_id_for(resolve_config("baseline", sim_seconds=30), 1, result.header.body_sha256)


def test_live_graph_equals_offline_projection(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("experiment-11", sim_seconds=20)
    out = tmp_path / "e11.mcap"
    # seed 2: 7 cycles decided in the first 20 s (seed 1 explores until 76 s since experiment 11 babbles when it is time to)
    result = _record(config, 2, out, neo4j_driver, neo4j_settings, cleanup, run_id=run_id)
    events, status = read_events(out)
    assert status.complete
    assert result.stats.outcomes["decide"] > 0, "plans were followed, so decision copies are in the graph"
    _check_plans(events)
    live = graph_fingerprint(neo4j_driver, neo4j_settings.database, result.header.run_id)
    offline_id = result.header.run_id + "-offline"
    cleanup.append(offline_id)
    project_events_as(neo4j_driver, neo4j_settings.database, events, offline_id)
    assert graph_fingerprint(neo4j_driver, neo4j_settings.database, offline_id) == live
    # and a log cut short projects to a different graph, so the equality means something
    project_events_as(neo4j_driver, neo4j_settings.database, events[: len(events) // 2], offline_id)
    assert graph_fingerprint(neo4j_driver, neo4j_settings.database, offline_id) != live


def test_rerecording_the_same_run_starts_from_a_clean_graph(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=8)
    first = _record(config, 4, tmp_path / "a.mcap", neo4j_driver, neo4j_settings, cleanup, run_id=run_id)
    fp = graph_fingerprint(neo4j_driver, neo4j_settings.database, first.header.run_id)
    second = _record(config, 4, tmp_path / "a.mcap", neo4j_driver, neo4j_settings, cleanup, run_id=run_id, force=True)
    assert second.header.run_id == first.header.run_id
    assert graph_fingerprint(neo4j_driver, neo4j_settings.database, second.header.run_id) == fp


def test_ctrl_c_ends_the_run_with_a_complete_log(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=60)
    out = tmp_path / "int.mcap"
    sent = []

    def on_step(stats) -> None:
        if stats.sim_ns >= 3 * 10**9 and not sent:
            sent.append(True)
            os.kill(os.getpid(), signal.SIGINT)

    result = _record(config, 1, out, neo4j_driver, neo4j_settings, cleanup, on_step=on_step, run_id=run_id)
    assert not result.completed and result.stats.ended == "interrupted"
    events, status = read_events(out)
    assert status.complete and events[-1].reason == "interrupted"
    assert 3 * 10**9 <= events[-1].t_ns < 5 * 10**9
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler, "the handler is restored"


def test_a_crash_leaves_a_readable_partial_and_keeps_the_old_log(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("baseline", sim_seconds=60)
    out = tmp_path / "crash.mcap"
    out.write_bytes(b"the previous log")

    def on_step(stats) -> None:
        if stats.sim_ns >= 4 * 10**9:
            raise RuntimeError("injected fault")

    with pytest.raises(RuntimeError, match="injected fault"):
        record(config, 1, out=out, driver=neo4j_driver, database=neo4j_settings.database, on_step=on_step,
               on_start=lambda header, partial: cleanup.append(header.run_id), run_id=run_id, force=True)
    assert cleanup, "the run started"
    assert out.read_bytes() == b"the previous log"
    events, status = read_events(partial_path(out))
    assert isinstance(events[-1], RunEnded) and events[-1].reason.startswith("error: RuntimeError: injected fault")
    assert any(isinstance(e, MicroActionExecuted) for e in events)


@pytest.mark.neo4j  # record() connects to the server before it checks the motor names
def test_bad_inputs_are_refused_before_anything_is_written(tmp_path) -> None:
    from mhbp.errors import ConfigError, LogError

    with pytest.raises(ConfigError, match="--sim-seconds"):
        resolve_config("baseline", sim_seconds=-1)
    with pytest.raises(ConfigError, match="did you mean 'human'"):
        resolve_config("baseline", tutor="humann")
    with pytest.raises(ConfigError, match="--seed"):
        record(resolve_config("baseline"), -3, out=tmp_path / "x.mcap")
    with pytest.raises(LogError, match="does not exist"):
        record(resolve_config("baseline"), 1, out=tmp_path / "missing" / "x.mcap")
    with pytest.raises(ConfigError, match="run id"):
        record(resolve_config("baseline"), 1, out=tmp_path / "x.mcap", run_id="bad id/../x")
    bad_motor = resolve_config("baseline")
    bad_motor = dataclasses.replace(bad_motor, micro_actions=dataclasses.replace(bad_motor.micro_actions, out_motors=("RArmShz",)))
    with pytest.raises(ConfigError, match="did you mean 'RArmShx'"):
        record(bad_motor, 1, out=tmp_path / "x.mcap", run_id="refused-run")
    assert list(tmp_path.iterdir()) == [], "no log, no .partial"
    assert dataclasses.replace(resolve_config("baseline", sim_seconds=5)).run.sim_seconds == 5


def _check_plans(events) -> None:
    """Each followed plan runs as a prefix of its steps, back to back, in plan order."""
    executed = [e.action_id for e in events if isinstance(e, MicroActionExecuted)]
    order = list(dict.fromkeys(executed))  # macro-actions in the order they started
    for i, e in enumerate(events):
        if not (isinstance(e, DecisionMade) and e.outcome == "decide"):
            continue
        plan = []
        for later in events[i + 1:]:
            if not (isinstance(later, MacroActionCreated) and later.engine == "decision" and later.t_ns == e.t_ns):
                break
            plan.append(later.action_id)
        assert plan, "a decided cycle logs its plan copies"
        ran = [a for a in plan if a in order]
        if not ran:
            assert e.t_ns >= events[-1].t_ns - 3 * 10**9, "only a plan decided at the very end may not start"
            continue
        assert ran == plan[: len(ran)], "the first step runs; dropped steps are a suffix"
        start = order.index(ran[0])
        assert order[start:start + len(ran)] == ran, "plan steps run back to back"


def test_fallbacks_follow_the_decision_outcome(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("experiment-08", sim_seconds=8)  # perceive, then explore, when undecided
    out = tmp_path / "e08.mcap"
    _record(config, 3, out, neo4j_driver, neo4j_settings, cleanup, run_id=run_id)
    events, _ = read_events(out)
    undecided = [i for i, e in enumerate(events) if isinstance(e, DecisionMade) and e.outcome == "perceive"]
    assert undecided, "nothing to decide from at the start: the engine asks to perceive"
    for i in undecided:
        made = [e for e in events[i + 1:i + 4] if isinstance(e, MacroActionCreated) and e.t_ns == events[i].t_ns]
        assert [m.engine for m in made][:1] == ["babbling"] and made[0].direction == "in"
        assert len(made) == 2 and made[1].engine in ("brainstorm", "babbling"), "then explore (experiment 2)"


def test_disabled_engines_never_act(tmp_path, neo4j_driver, neo4j_settings, cleanup, run_id) -> None:
    config = resolve_config("experiment-02", sim_seconds=6)  # would explore on every undecided cycle
    config = dataclasses.replace(
        config,
        babbling=dataclasses.replace(config.babbling, enabled=False),
        brainstorm=dataclasses.replace(config.brainstorm, enabled=False),
    )
    out = tmp_path / "quiet.mcap"
    result = _record(config, 1, out, neo4j_driver, neo4j_settings, cleanup, run_id=run_id)
    events, _ = read_events(out)
    assert not any(isinstance(e, MacroActionCreated) for e in events)
    assert result.stats.cycles >= 5 and result.stats.micro_actions == 0


def _no_graph_reads(config):  # noqa: ANN001, ANN202 - a run none of whose engines reads the graph
    import dataclasses as dc

    return dc.replace(config, decision=dc.replace(config.decision, enabled=False),
                      brainstorm=dc.replace(config.brainstorm, enabled=False))


def test_graph_after_projects_the_finished_log_and_none_leaves_the_graph_alone(tmp_path, run_id, cleanup, neo4j_driver, neo4j_settings) -> None:
    from projections.fingerprint import graph_fingerprint
    from projections.graph import GraphProjector
    from projections.project import project_events_as
    from recorders.reader import read_events

    cleanup.extend([run_id, run_id + "-fresh"])
    db = neo4j_settings.database
    config = _no_graph_reads(resolve_config("baseline", sim_seconds=4))
    after = record(config, 1, out=tmp_path / "after.mcap", driver=neo4j_driver, database=db, run_id=run_id, graph="after")
    assert after.graph == "after" and after.completed
    events, _ = read_events(after.path)
    project_events_as(neo4j_driver, db, events, run_id + "-fresh")
    projected = graph_fingerprint(neo4j_driver, db, run_id)
    assert projected == graph_fingerprint(neo4j_driver, db, run_id + "-fresh")
    position = GraphProjector(neo4j_driver, db).position(run_id)
    assert position == len(events) - 1
    # --graph none writes no graph, and leaves the one stored under its run id as it was (no driver is used)
    none = record(config, 1, out=tmp_path / "none.mcap", run_id=run_id, graph="none")
    assert none.graph == "none" and none.path.read_bytes() == after.path.read_bytes()  # the graph never shapes the log
    assert GraphProjector(neo4j_driver, db).position(run_id) == position
    assert graph_fingerprint(neo4j_driver, db, run_id) == projected


def test_graph_modes_are_checked_before_anything_runs(tmp_path) -> None:
    from mhbp.errors import ConfigError

    import dataclasses as dc

    config = resolve_config("baseline", sim_seconds=2)
    with pytest.raises(ConfigError, match=r"not a graph mode \(did you mean 'live'\?\)"):
        record(config, 0, out=tmp_path / "x.mcap", graph="lve")
    neo4j_memory = dc.replace(config, decision=dc.replace(config.decision, memory="neo4j"))
    for mode in ("none", "after"):  # the neo4j memory reads the graph every cycle: it needs it live
        with pytest.raises(ConfigError, match="reads it every cycle"):
            record(neo4j_memory, 0, out=tmp_path / "x.mcap", graph=mode)
    assert not list(tmp_path.iterdir())
