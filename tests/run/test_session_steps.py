"""The step API of a session (``Session.step``/``act``/``interrupt``): the one loop, paused at the ticks
of an engine driven from outside (real MuJoCo, no Neo4j, no Gymnasium)."""

from __future__ import annotations

import pytest

from mhbp.body import load_body
from mhbp.errors import ConfigError
from mhbp.gym.config import env_config
from mhbp.run.graph_sink import no_graph_sink
from mhbp.run.header import make_header
from mhbp.run.record import open_recording, record, resolve_config
from mhbp.run.session import Session
from recorders.events import ActionChosen, Event, MacroActionCreated
from recorders.reader import read_events


class _Sink:
    def __init__(self) -> None:
        self.events: list[Event] = []

    def write(self, event: Event) -> int:
        self.events.append(event)
        return len(self.events)


def session_of(config, seed: int = 0) -> tuple[Session, _Sink]:  # noqa: ANN001
    body = load_body(config.body.path)
    header = make_header(config, seed, body)
    sink = _Sink()
    return Session(config, seed, body, header, writer=sink, graph_sink=no_graph_sink(run_id=header.run_id, mode="none")), sink


def test_a_run_with_no_driven_engine_steps_straight_to_its_end_with_the_same_events() -> None:
    config = resolve_config("experiment-11", sim_seconds=4, tutor="scripted")
    ran, ran_events = session_of(config, 3)
    ran.run()
    stepped, stepped_events = session_of(config, 3)
    assert stepped.step() is None and stepped.loop_ended  # nothing pauses the loop: it ran to its end
    assert stepped.step() is None
    assert stepped_events.events == ran_events.events and len(ran_events.events) > 20
    assert stepped.stats.ended == ran.stats.ended == "completed"


def test_the_loop_pauses_at_every_tick_and_takes_the_given_action() -> None:
    session, sink = session_of(env_config("arm-over-head", 0.5), 1)
    pauses = []
    while len([p for p in pauses if p.wants_action]) < 3:
        pause = session.step()
        pauses.append(pause)
        if pause.wants_action:
            session.act(4)
    assert [(p.t_ns, p.wants_action) for p in pauses[:4]] == [  # the look at all six joints, then decisions
        (500_000_000, False), (1_000_000_000, False), (1_500_000_000, False), (2_000_000_000, True)]
    assert all(p.engine == "gym" for p in pauses) and pauses[-1].t_ns == 3_000_000_000
    session.step()
    chosen = [e for e in sink.events if isinstance(e, ActionChosen)]
    assert [(e.t_ns, e.action, e.label) for e in chosen] == [(t, 4, "RArmShx+0.6") for t in (2_000_000_000, 2_500_000_000, 3_000_000_000)]
    following = [sink.events[sink.events.index(e) + 1] for e in chosen]
    assert all(isinstance(m, MacroActionCreated) and m.t_ns == e.t_ns for m, e in zip(following, chosen))


def test_the_step_api_refuses_what_would_break_the_loop() -> None:
    session, _ = session_of(env_config("reach", 0.5), 2)
    with pytest.raises(ConfigError, match="not waiting for an action"):
        session.act(0)
    while not (pause := session.step()).wants_action:
        assert pause.t_ns < 2_000_000_000
    with pytest.raises(ConfigError, match="is not one of its 13 actions"):
        session.act(13)
    with pytest.raises(ConfigError, match="is not one of its 13 actions"):
        session.act(True)
    with pytest.raises(ConfigError, match="waits for an action at t=2.000 s"):
        session.step()  # no action given
    with pytest.raises(ConfigError, match="being stepped"):
        session.run()
    stats = session.interrupt()
    assert stats.ended == "interrupted" and session.loop_ended and session.step() is None


def test_a_driven_engine_with_nobody_to_drive_it_is_an_error_not_a_hang() -> None:
    session, _ = session_of(env_config("arm-over-head", 0.5), 0)
    with pytest.raises(ConfigError, match="engine 'gym' waits for an action at t=2.000 s and nothing gives it one"):
        session.run()


def test_an_open_recording_closes_its_log_when_the_block_ends(tmp_path) -> None:  # noqa: ANN001
    out = tmp_path / "run.mcap"
    with open_recording(env_config("arm-over-head", 0.5), 5, out=out, graph="none", handle_sigint=False) as recording:
        session = recording.session
        while not session.step().wants_action:
            pass
        session.act(0)
        session.step()
        assert recording.partial.exists() and not out.exists()
    assert recording.result is not None and recording.result.path == out and not recording.result.completed
    events, status = read_events(out)
    assert status.complete and status.ended == "interrupted" and events[-1].t_ns == 2_500_000_000
    assert sum(isinstance(e, ActionChosen) for e in events) == 1


def test_an_error_in_the_block_ends_the_log_and_keeps_the_partial(tmp_path) -> None:  # noqa: ANN001
    out = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError, match="the agent failed"):
        with open_recording(env_config("arm-over-head", 0.5), 5, out=out, graph="none", handle_sigint=False) as recording:
            recording.session.step()
            raise RuntimeError("the agent failed")
    assert not out.exists()
    _, status = read_events(recording.partial)
    assert status.ended.startswith("error: RuntimeError: the agent failed")


def test_record_refuses_a_gym_run_before_writing_anything(tmp_path) -> None:  # noqa: ANN001
    with pytest.raises(ConfigError, match="'mhbp record' cannot run it"):
        record(env_config("arm-over-head", 0.5), 0, out=tmp_path / "x.mcap", graph="none")
    assert list(tmp_path.iterdir()) == []
