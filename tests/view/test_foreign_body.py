"""A body other than the Atlas (the gymnasium humanoid's MJCF: free-floating, torque motors, unnamed
cameras) records, renders and exports like the Atlas."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mhbp.run.record import record, resolve_config
from mhbp.view.foxglove import export_foxglove
from mhbp.view.frames import resimulate
from mhbp.view.scene import frame_names
from mhbp.view.video import render_video
from tests.view.foxglove_read import read_messages
from tests.view.test_video import decode

pytestmark = pytest.mark.slow  # renders hundreds of frames with software OpenGL
gymnasium = pytest.importorskip("gymnasium")
HUMANOID = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets" / "humanoid.xml"


@pytest.fixture(scope="module")
def humanoid_log(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("humanoid") / "humanoid.mcap"
    config = resolve_config("baseline", sim_seconds=2, tutor="none", body=str(HUMANOID))
    record(config, 2, out=out, handle_sigint=False, graph="none")
    return out


def test_gymnasium_humanoid_renders_and_exports(humanoid_log, tmp_path) -> None:
    resim = resimulate(humanoid_log, fps=30)
    assert resim.header.body_name == "humanoid" and resim.frames == 60
    assert np.abs(resim.qpos[-1] - resim.qpos[0]).max() > 0.01  # it moved (and fell) during the run

    video = tmp_path / "humanoid.mp4"
    render_video(resim, video, size=(128, 96))
    frames = decode(video)
    assert frames.shape == (60, 96, 128, 3) and frames[30].astype(float).std() > 20

    out = tmp_path / "humanoid.foxglove.mcap"
    export_foxglove(resim, out)
    _, decoded = read_messages(out)
    tf = [m for topic, _, m in decoded if topic == "/tf"]
    names = frame_names(resim.body.model)
    assert len(tf) == 60 and len(names) == resim.body.model.nbody > 10
    assert all(sorted(x.child_frame_id for x in m.transforms) == sorted(names[1:]) for m in tf)
    assert any(topic == "/scene" for topic, _, _ in decoded)
