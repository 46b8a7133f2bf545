"""Pure logic of the views: frame times, sizes, the overlay's facts, events as Foxglove messages, the layout."""

from __future__ import annotations

import json

import pytest

from mhbp.errors import ViewError
from mhbp.view.foxglove import JSON_SCHEMAS, OUTCOMES, EventMessages
from mhbp.view.frames import FrameClock
from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES, TutorRejected, TutorReward, parse_message
from mhbp.view.layout import LAYOUT_PATH, TUTOR_TOPIC, layout_json
from mhbp.view.live import view_message
from mhbp.view.overlay import LABELS, MAX_LINES, OverlayTrack, describe_action, text_width, wrap, wrap_rows
from mhbp.view.video import parse_size
from recorders.events import (
    CandidatePath,
    DecisionMade,
    FeedbackGiven,
    InputRejected,
    MacroActionCreated,
    MicroActionExecuted,
    MicroCall,
)

S = 1_000_000_000


def test_frame_clock_counts_fps_times_seconds() -> None:
    clock = FrameClock.for_run(10 * S, fps=30)
    assert clock.count == 300 and clock.time_of(0) == 0 and clock.time_of(30) == S
    assert FrameClock.for_run(10 * S, fps=30, speed=2).count == 150
    assert FrameClock.for_run(10 * S, fps=30, speed=2).time_of(1) == round(2 * S / 30)
    window = FrameClock.for_run(10 * S, fps=10, t_from=2, t_to=4.5)
    assert window.count == 25 and window.start_ns == 2 * S and window.times[-1] == round(4.4 * S)
    assert FrameClock.for_run(10 * S, fps=10, t_to=99).count == 100  # clamped to the run's end


@pytest.mark.parametrize(("kw", "needle"), [
    ({"fps": 0}, "--fps 0"), ({"speed": -1}, "--speed -1"), ({"fps": 1000}, "240"),
    ({"t_from": 10}, "--from 10"), ({"t_from": 4, "t_to": 3}, "--to 3"), ({"t_from": -1}, "--from -1"),
    ({"fps": 1, "speed": 9, "t_to": 1}, "makes no frame"),
])
def test_frame_clock_refuses_bad_windows(kw: dict, needle: str) -> None:
    with pytest.raises(ViewError, match=needle.replace("-", r"\-")):
        FrameClock.for_run(10 * S, **kw)


def test_parse_size() -> None:
    assert parse_size("640x480") == (640, 480) and parse_size(" 32X16 ") == (32, 16)
    for bad, needle in (("640", "WIDTHxHEIGHT"), ("641x480", "even"), ("8x8", "16 to 4096"), ("axb", "WIDTHxHEIGHT")):
        with pytest.raises(ViewError, match=needle):
            parse_size(bad)
    assert parse_size("641x481", even=False) == (641, 481)


def _macro(t: float, action_id: int, engine: str, n: int = 3) -> MacroActionCreated:
    calls = tuple(MicroCall("function_0002", {"motor": "RArmShx", "position": 0.1}) for _ in range(n))
    return MacroActionCreated(t_ns=round(t * S), action_id=action_id, engine=engine, calls=calls)


def _micro(t: float, action_id: int, index: int, function: str = "function_0002", **params) -> MicroActionExecuted:
    return MicroActionExecuted(t_ns=round(t * S), action_id=action_id, index=index, function=function,
                               params=params or {"motor": "RArmShx"}, direction="out")


def _decision(t: float, cycle: int, outcome: str, best: float | None) -> DecisionMade:
    path = CandidatePath(start_state=1, node_ids=(1, 2), rewards=(1.0,), steps=1, value=1.0, action_ids=(3,))
    return DecisionMade(t_ns=round(t * S), cycle=cycle, state_id=5, similar_states=(1, 2), candidates=(path,),
                        chosen=0 if outcome == "decide" else None, best_value=best, outcome=outcome, reason="r")


def test_overlay_names_the_acting_engine_its_action_the_last_reward_and_decision() -> None:
    events = [
        _macro(1.0, 3, "babbling"), _micro(1.0, 3, 0), _micro(1.25, 3, 1),
        FeedbackGiven(t_ns=round(1.3 * S), reward_id=4, value=10.0, source="tutor"),
        _decision(2.0, 1, "perceive", None),
        _macro(2.0, 6, "decision", 1), _micro(2.0, 6, 0, "function_0004", seconds=1.0),
        _decision(4.0, 2, "decide", 3.5),
    ]
    track = OverlayTrack(events, micro_seconds=0.25)
    first = track.at(0)
    assert (first.engine, first.action, first.reward, first.decision) == ("idle", "-", "-", "-")
    busy = track.at(round(1.3 * S))
    assert busy.engine == "babbling" and busy.action.startswith("#3 x3: 0002 RArmShx")
    assert busy.reward == "+10 (tutor) at 1.30 s" and busy.decision == "-"
    assert track.at(round(1.6 * S)).engine == "idle"  # the last call (1.25 s + 0.25 s) is over
    waiting = track.at(round(3.1 * S))  # function_0004 waits 1 s on top of its 0.25 s
    assert waiting.engine == "decision" and waiting.decision == "cycle 1: perceive"
    assert track.at(round(3.3 * S)).engine == "idle"
    assert track.at(4 * S).decision == "cycle 2: decide, best +3.50"
    labels, values = track.at(4 * S).columns()
    assert labels.split("\n") == ["time", "engine", "action", "reward", "decision"]
    assert values.split("\n")[0].strip() == "4.00 s"


def test_describe_action_names_every_call() -> None:
    text = describe_action(_macro(0, 12, "brainstorm", 9))
    assert text == "#12 x9: " + ", ".join(["0002 RArmShx"] * 9)
    assert describe_action(_macro(0, 5, "babbling", 1)) == "#5 x1: 0002 RArmShx"


MONO = text_width([9] * 128)
"""A font of 9-pixel characters."""


def test_a_long_value_wraps_at_its_commas_instead_of_being_cut() -> None:
    value = describe_action(_macro(0, 12, "brainstorm", 4))  # 8 + 4 x 12 + 3 x 2 = 62 characters
    lines = wrap(value, 30 * 9, MONO)
    assert lines == ["#12 x4: 0002 RArmShx,", "0002 RArmShx, 0002 RArmShx,", "0002 RArmShx"]
    assert " ".join(lines) == value and all(MONO(line) <= 30 * 9 for line in lines)
    assert not any("..." in line or "\u2026" in line for line in lines)
    assert wrap("short", 100, MONO) == ["short"] and wrap("", 100, MONO) == [""]
    assert wrap("abcdefghij", 4 * 9, MONO) == ["abcd", "efgh", "ij"]  # a word wider than a line is broken inside


def test_a_value_beyond_the_line_cap_says_how_many_items_are_left_out() -> None:
    value = describe_action(_macro(0, 7, "babbling", 12))
    lines = wrap(value, 30 * 9, MONO)
    assert len(lines) == MAX_LINES and all(MONO(line) <= 30 * 9 for line in lines)
    shown = " ".join(lines).count("0002 RArmShx")
    assert lines[-1].endswith(f" +{12 - shown} more") and lines[-1].split(" +")[0].endswith(",")


def test_wrapped_rows_keep_labels_and_values_aligned() -> None:
    labels, values = wrap_rows(LABELS, ("   1.00 s", "babbling", describe_action(_macro(0, 3, "babbling", 3)), "-", "-"),
                               20 * 9, MONO)
    assert labels.split("\n") == ["time", "engine", "action", "", "", "reward", "decision"]
    assert values.split("\n") == ["   1.00 s", "babbling", "#3 x3: 0002 RArmShx,", "0002 RArmShx,", "0002 RArmShx", "-", "-"]


def test_events_become_plottable_numbers_and_log_lines() -> None:
    messages = EventMessages()
    out = messages.of(FeedbackGiven(t_ns=S, reward_id=1, value=-0.5, source="pain"))
    out += messages.of(FeedbackGiven(t_ns=2 * S, reward_id=2, value=10.0, source="tutor", note="good"))
    topics = [topic for topic, _ in out]
    assert topics == ["/mhbp/reward", "/mhbp/log", "/mhbp/reward", "/mhbp/tutor", "/mhbp/log"]
    rewards = [p for t, p in out if t == "/mhbp/reward"]
    assert [r["cumulative"] for r in rewards] == [-0.5, 9.5] and rewards[1]["timestamp"] == {"sec": 2, "nsec": 0}
    assert [p for t, p in out if t == "/mhbp/tutor"][0]["value"] == 10.0
    (tutor, line), = [messages.of(InputRejected(t_ns=3 * S, reason="bad token", size=12))]
    assert tutor == ("/mhbp/tutor", {"timestamp": {"sec": 3, "nsec": 0}, "value": 0.0, "rejected": 1, "note": "bad token"})
    assert line[1][0] == "warning"
    decision = dict(messages.of(_decision(4.0, 7, "decide", 2.0)))["/mhbp/decision"]
    assert decision["outcome_code"] == OUTCOMES.index("decide") == 0 and decision["decided"] == 1
    assert decision["candidates"] == 1 and decision["similar_states"] == 2 and decision["best_value"] == 2.0
    painful = MicroActionExecuted(t_ns=S, action_id=1, index=0, function="function_0002", params={}, direction="out",
                                  joint="RArmShx", commanded=9.0, applied=1.5, pain=True)
    assert messages.of(painful)[0][1][0] == "warning"


def test_number_topics_match_their_json_schemas() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    messages = EventMessages()
    produced = messages.of(FeedbackGiven(t_ns=S, reward_id=1, value=1.0, source="tutor"))
    produced += messages.of(InputRejected(t_ns=S, reason="x"))
    produced += messages.of(_decision(1.0, 1, "brainstorm", None))
    seen = set()
    for topic, payload in produced:
        if topic in JSON_SCHEMAS:
            jsonschema.Draft202012Validator(JSON_SCHEMAS[topic][1]).validate(payload)
            seen.add(topic)
    assert seen == set(JSON_SCHEMAS)


def test_shipped_layout_is_the_generated_one_with_3d_plot_and_log() -> None:
    assert LAYOUT_PATH.read_text() == layout_json(), "re-generate it: python -c 'from mhbp.view.layout import write_layout; write_layout()'"
    layout = json.loads(layout_json())
    panels: list[dict] = []

    def walk(node: dict) -> None:
        if node.get("type") == "panel":
            panels.append(node)
        for item in node.get("items", []):
            walk(item["content"])

    walk(layout["content"])
    kinds = {p["panelType"]: p for p in panels}
    assert {"ThreeDee", "Plot", "Log"} <= set(kinds)
    assert kinds["ThreeDee"]["config"]["followTf"] == "world"
    plotted = {path["value"] for p in panels if p["panelType"] == "Plot" for path in p["config"]["paths"]}
    assert {"/mhbp/reward.value", "/mhbp/reward.cumulative", "/mhbp/decision.outcome_code"} <= plotted
    assert kinds["Log"]["config"]["topicToRender"] == "/mhbp/log"
    publish = [p["config"] for p in panels if p["panelType"] == "Publish"]
    assert [c["topicName"] for c in publish] == [TUTOR_TOPIC, TUTOR_TOPIC]
    # what each button sends is a reward the recording accepts once this process adds the run's token
    sent = [parse_message(view_message(c["value"].encode(), "tok"), "tok") for c in publish]
    assert sent == [TutorReward(10.0, "from Foxglove"), TutorReward(-10.0, "from Foxglove")]


def test_a_published_payload_becomes_a_tutor_message_or_goes_as_it_came() -> None:
    """The view adds the run's token (over any the client sent) and the type; what is not a JSON
    object goes unchanged, so the recording refuses it with its own reason."""
    assert parse_message(view_message(b'{"value": 3, "note": "ok", "token": "guess"}', "tok"), "tok") == TutorReward(3.0, "ok")
    for raw, reason in ((b"not json", "not JSON"), (b"[1, 2]", "not a JSON object"), (b"\xff\xfe", "not UTF-8")):
        assert view_message(raw, "tok") == raw
        rejected = parse_message(view_message(raw, "tok"), "tok")
        assert isinstance(rejected, TutorRejected) and reason in rejected.reason
    bad = parse_message(view_message(b'{"value": "ten"}', "tok"), "tok")
    assert isinstance(bad, TutorRejected) and "'value' must be a number" in bad.reason and "tok" not in bad.reason
    huge = view_message(b'{"value": 1, "note": "' + b"x" * 10_000 + b'"}', "tok")
    assert len(huge) == MAX_MESSAGE_BYTES + 1 and "oversized" in parse_message(huge, "tok").reason


def test_free_camera_follows_a_body_that_moves_away_but_not_one_that_moves_a_little() -> None:
    import mujoco
    import numpy as np

    from mhbp.view.frames import pose_data
    from mhbp.view.video import Follower, framing_camera

    model = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body name='ball' pos='0 0 1'><freejoint/><geom type='sphere' size='0.2'/>"
        "</body></worldbody></mujoco>")
    qpos = np.array(model.qpos0)
    data = pose_data(model, qpos)
    camera = framing_camera(model, data)
    follow = Follower(model, data, camera)
    start = np.array(camera.lookat)
    nudged = qpos.copy()
    nudged[0] += 0.5 * follow.zone  # inside the dead zone: the camera stays
    follow.update(pose_data(model, nudged))
    assert np.array_equal(camera.lookat, start)
    gone = qpos.copy()
    gone[0] += 5.0  # far away: the camera follows to the edge of the zone
    follow.update(pose_data(model, gone))
    target = np.array(pose_data(model, gone).subtree_com[1]) + follow.offset
    assert np.linalg.norm(target - camera.lookat) == pytest.approx(follow.zone)
    assert camera.lookat[0] > start[0] + 4.0
