"""``mhbp export foxglove`` on a shipped log: read back with the plain ``mcap`` package, every schema a
Foxglove well-known one (or a declared JSON Schema for the number topics), every message decoding with it,
transforms for every body from the model's initial pose on, the run's events on their topics."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
from foxglove import messages as fm

from mhbp.body import Controller, load_body
from mhbp.config.model import RunConfig
from mhbp.errors import ViewError
from mhbp.paths import LOGS_DIR
from mhbp.view.foxglove import JSON_SCHEMAS, export_foxglove
from mhbp.view.frames import resimulate
from mhbp.view.scene import frame_names, visible_geoms
from recorders.events import DecisionMade, FeedbackGiven, MacroActionCreated
from tests.harness import invoke
from tests.view.foxglove_read import read_messages

WELL_KNOWN = {"/tf": fm.FrameTransforms, "/scene": fm.SceneUpdate, "/mhbp/log": fm.Log}
SECONDS = 4.0


@pytest.fixture(scope="module")
def exp09():
    """Experiment 9's first 4 s (painless rewards, two decision cycles) re-simulated at 30 Hz."""
    return resimulate(LOGS_DIR / "experiment-09.mcap", fps=30, t_to=SECONDS)


@pytest.fixture(scope="module")
def exported(exp09, tmp_path_factory):
    out = tmp_path_factory.mktemp("fox") / "exp09.mcap"
    result = export_foxglove(exp09, out)
    return result, read_messages(out)


def test_every_schema_is_well_known_or_declared_json_and_every_message_decodes(exported) -> None:
    result, (channels, decoded) = exported
    # the SDK writes a channel with its first message: no tutor input in these 4 s, no /mhbp/tutor
    assert set(channels) == set(WELL_KNOWN) | {"/mhbp/reward", "/mhbp/decision"}
    for topic, (schema, _) in channels.items():
        if topic in WELL_KNOWN:
            sdk = WELL_KNOWN[topic].get_schema()
            assert (schema.name, schema.encoding, schema.data) == (sdk.name, sdk.encoding, sdk.data)
            assert schema.name.startswith("foxglove.")
        else:
            assert (schema.name, schema.encoding) == (JSON_SCHEMAS[topic][0], "jsonschema")
    assert len(decoded) > 120 and result.bytes == result.path.stat().st_size


def test_transforms_cover_every_body_at_30_hz_from_the_initial_pose(exp09, exported) -> None:
    _, (_, decoded) = exported
    model = exp09.body.model
    names = frame_names(model)
    tf = [(t, m) for topic, t, m in decoded if topic == "/tf"]
    assert len(tf) == 30 * SECONDS
    assert [t for t, _ in tf] == [round(k * 1e9 / 30) for k in range(len(tf))]
    for _, msg in tf:
        assert sorted(x.child_frame_id for x in msg.transforms) == sorted(names[1:])
        assert {x.parent_frame_id for x in msg.transforms} == {"world"}
    # the first frame is the pose the controller sets up before any physics step
    body = load_body("atlas")
    Controller(body, RunConfig())
    mujoco.mj_forward(body.model, body.data)
    first = {x.child_frame_id: x for x in tf[0][1].transforms}
    for b in range(1, model.nbody):
        x = first[names[b]]
        assert np.allclose([x.translation.x, x.translation.y, x.translation.z], body.data.xpos[b], atol=1e-12)
        assert np.allclose([x.rotation.w, x.rotation.x, x.rotation.y, x.rotation.z], body.data.xquat[b], atol=1e-12)
    last = {x.child_frame_id: x for x in tf[-1][1].transforms}
    moved = [np.linalg.norm([last[n].translation.x - first[n].translation.x, last[n].translation.y - first[n].translation.y,
                             last[n].translation.z - first[n].translation.z]) for n in names[1:]]
    assert max(moved) > 0.01  # the body moved in these 4 s, and the transforms show it


def test_scene_has_a_primitive_for_every_visible_geom(exp09, exported) -> None:
    _, (_, decoded) = exported
    model = exp09.body.model
    scenes = [m for topic, _, m in decoded if topic == "/scene"]
    assert scenes, "no scene update"
    entities = scenes[0].entities
    names = frame_names(model)
    assert {e.frame_id for e in entities} <= set(names) and all(e.frame_locked for e in entities)
    expected = 0
    for g in visible_geoms(model):
        kind = int(model.geom_type[g])
        expected += 3 if kind == mujoco.mjtGeom.mjGEOM_CAPSULE else 1
    got = sum(len(e.cubes) + len(e.spheres) + len(e.cylinders) for e in entities)
    assert got == expected and expected > 10


def test_events_are_on_their_own_topics(exp09, exported) -> None:
    _, (_, decoded) = exported
    window = [e for e in exp09.events if e.t_ns < SECONDS * 1e9]
    rewards = [e for e in window if isinstance(e, FeedbackGiven)]
    decisions = [e for e in window if isinstance(e, DecisionMade)]
    got = [m for topic, _, m in decoded if topic == "/mhbp/reward"]
    assert [m["value"] for m in got] == [e.value for e in rewards] and rewards
    assert got[-1]["cumulative"] == pytest.approx(sum(e.value for e in rewards))
    assert [m["cycle"] for topic, _, m in decoded if topic == "/mhbp/decision"] == [e.cycle for e in decisions] and decisions
    lines = [m.message for topic, _, m in decoded if topic == "/mhbp/log"]
    assert sum("made macro-action" in line for line in lines) == sum(isinstance(e, MacroActionCreated) for e in window)
    assert lines[0].startswith(f"run {exp09.header.run_id}")


def test_export_needs_30_hz_and_leaves_no_file_when_it_fails(tmp_path: Path) -> None:
    slow = resimulate(LOGS_DIR / "baseline.mcap", fps=10, t_to=1)
    with pytest.raises(ViewError, match="below 30"):
        export_foxglove(slow, tmp_path / "slow.mcap")
    fast = resimulate(LOGS_DIR / "baseline.mcap", fps=30, t_to=1)

    def boom(k: int) -> None:
        if k == 3:
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        export_foxglove(fast, tmp_path / "cut.mcap", on_frame=boom)
    assert list(tmp_path.iterdir()) == []


def test_cli_export(tmp_path: Path) -> None:
    out = tmp_path / "b.mcap"
    result = invoke("export", "foxglove", "baseline", "-o", out, "--to", "1", "-q")
    assert result.code == 0, result.output
    assert "30 poses of 15 bodies" in result.output and "MB per simulated minute" in result.output
    _, decoded = read_messages(out)
    assert sum(topic == "/tf" for topic, _, _ in decoded) == 30


@pytest.mark.slow
def test_every_shipped_log_exports(tmp_path: Path) -> None:
    """Each shipped log re-simulates (its first second) and exports transforms of every body."""
    from mhbp.replay.shipped import SHIPPED, shipped_path

    for name in SHIPPED:
        resim = resimulate(shipped_path(name), fps=30, t_to=1)
        out = tmp_path / f"{name}.mcap"
        export_foxglove(resim, out)
        _, decoded = read_messages(out)
        tf = [m for topic, _, m in decoded if topic == "/tf"]
        assert len(tf) == 30 and len(tf[0].transforms) == resim.body.model.nbody - 1, name
