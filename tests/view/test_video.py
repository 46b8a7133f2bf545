"""``mhbp render`` on shipped logs (real MuJoCo re-simulation, real Neo4j, real ffmpeg): frame count,
content, where the arm moves and where it rests, determinism (also across the number of rendering
processes), the two looks, the overlay wrapped in the real font, no half-written files, GIF, CLI."""

from __future__ import annotations

import os
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from mhbp.paths import LOGS_DIR
from mhbp.view.frames import Resim, pose_data, resimulate
from mhbp.view.overlay import LABELS, MAX_LINES
from mhbp.view.pool import WORKER_CODE, FrameDrawer
from mhbp.view.video import frame_pictures, plan_frames, render_video
from tests.harness import invoke, run, spawn

pytestmark = pytest.mark.slow  # renders hundreds of frames with software OpenGL
SIZE = (160, 120)


def decode(path: Path) -> np.ndarray:
    """Every frame of a video as ``(frames, h, w, 3)`` uint8, decoded by ffmpeg."""
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    width, height = meta["size"]
    frames = [np.frombuffer(chunk, dtype=np.uint8).reshape(height, width, 3) for chunk in reader]
    return np.array(frames)


@pytest.fixture(scope="module")
def exp10():
    """Experiment 10 (only the right arm moves) re-simulated for its first 10 s at 10 frames per second."""
    return resimulate(LOGS_DIR / "experiment-10.mcap", fps=10, t_to=10)


@pytest.fixture(scope="module")
def exp10_video(exp10, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("video") / "exp10.mp4"
    render_video(exp10, out, size=SIZE)
    return out


def test_a_render_has_fps_times_seconds_frames_that_are_not_blank(exp10, exp10_video) -> None:
    assert exp10.frames == 100 and exp10.notes == []
    frames = decode(exp10_video)
    assert frames.shape == (100, SIZE[1], SIZE[0], 3)
    assert exp10_video.read_bytes()[4:8] == b"ftyp"  # an MP4 container
    for k in (0, 50, 99):
        assert frames[k].astype(float).std() > 20, f"frame {k} looks blank"


def test_two_renders_decode_to_identical_frames(exp10, exp10_video, tmp_path) -> None:
    again = tmp_path / "again.mp4"
    render_video(exp10, again, size=SIZE)
    assert np.array_equal(decode(again), decode(exp10_video))


def test_frames_differ_where_the_arm_moves_and_match_where_it_rests(exp10, tmp_path) -> None:
    out = tmp_path / "plain.mp4"
    render_video(exp10, out, size=SIZE, overlay=False)  # the overlay's clock changes every frame
    frames = decode(out).astype(float)
    model = exp10.body.model
    where = np.array([np.array(pose_data(model, q).geom_xpos) for q in exp10.qpos])  # (frames, geoms, 3)
    change = np.linalg.norm(np.diff(where, axis=0), axis=2).max(axis=1)  # farthest a geom moved between frames, m
    resting = [k for k in range(len(change)) if change[k] < 1e-4]
    moving = [k for k in range(len(change)) if change[k] > 0.03]
    assert len(resting) >= 5 and len(moving) >= 5, (resting, moving)
    # pixels whose colour changed visibly (more than 16 of 255 in some channel) from one frame to the next
    changed = [int((np.abs(frames[k + 1] - frames[k]).max(axis=2) > 16).sum()) for k in range(len(change))]
    assert max(changed[k] for k in resting) <= 3, [changed[k] for k in resting]
    assert min(changed[k] for k in moving) >= 10, [changed[k] for k in moving]


def _first(resim: Resim, frames: int) -> Resim:
    """``resim`` cut to its first ``frames`` frames."""
    return Resim(resim.path, resim.header, resim.events, resim.body, resim.clock, resim.times_ns[:frames],
                 resim.qpos[:frames], resim.notes)


@pytest.mark.parametrize("quality", ["fast", "high"])
def test_frames_are_the_same_whatever_the_number_of_processes(exp10, quality: str) -> None:
    """One process draws every frame, or three share them (each every third frame, its own GL context)."""
    clip = _first(exp10, 40)  # the arm moves in these four seconds: the frames differ from each other
    one = np.array([rgb.copy() for _, rgb in frame_pictures(clip, SIZE, quality=quality, workers=1)])
    three = np.array([rgb.copy() for _, rgb in frame_pictures(clip, SIZE, quality=quality, workers=3)])
    assert one.shape == (40, SIZE[1], SIZE[0], 3)
    assert len({frame.tobytes() for frame in one}) > 10, "the clip's frames are not all alike"
    differing = [k for k in range(40) if not np.array_equal(one[k], three[k])]
    assert differing == [], f"frames {differing} differ between 1 and 3 processes"


def test_videos_are_byte_identical_whatever_the_number_of_processes(exp10, tmp_path) -> None:
    clip = _first(exp10, 30)
    render_video(clip, tmp_path / "one.mp4", size=SIZE, workers=1)
    render_video(clip, tmp_path / "two.mp4", size=SIZE, workers=2)
    assert (tmp_path / "one.mp4").read_bytes() == (tmp_path / "two.mp4").read_bytes()


def test_the_fast_look_is_the_default_and_high_is_the_bodys_own(exp10) -> None:
    clip = _first(exp10, 2)
    default = [rgb.copy() for _, rgb in frame_pictures(clip, SIZE, workers=1)]
    fast = [rgb.copy() for _, rgb in frame_pictures(clip, SIZE, quality="fast", workers=1)]
    high = [rgb.copy() for _, rgb in frame_pictures(clip, SIZE, quality="high", workers=1)]
    assert all(np.array_equal(a, b) for a, b in zip(default, fast))
    # multisampling smooths the body's edges: some pixels differ, most do not
    changed = (np.abs(high[0].astype(int) - fast[0].astype(int)).max(axis=2) > 0).mean()
    assert 0.001 < changed < 0.5, changed


def test_the_overlay_wraps_a_long_macro_action_in_the_real_font(exp10) -> None:
    plan = plan_frames(_first(exp10, 1), (320, 240))
    action = "#12 x9: " + ", ".join(f"000{i % 8 + 1} RArmShx" for i in range(9))
    drawer = FrameDrawer(plan)
    try:
        labels, values = drawer.overlay_text(("   1.00 s", "brainstorm", action, "+10 (tutor) at 0.50 s", "-"))
        widths = [drawer.text_width(line) for line in values.split("\n")]
        budget = drawer.value_px
    finally:
        drawer.close()
    label_lines, value_lines = labels.split("\n"), values.split("\n")
    assert len(label_lines) == len(value_lines) and [x for x in label_lines if x] == list(LABELS)
    action_lines = value_lines[2:2 + 1 + label_lines[3:].index("reward")]
    assert 2 <= len(action_lines) <= MAX_LINES and max(widths) <= budget < 320
    assert not any("..." in line for line in value_lines)
    assert action_lines[0].startswith("#12 x9: 0001 RArmShx,") and action_lines[-1].endswith(" more")


def test_an_interrupted_render_leaves_no_file(exp10, tmp_path) -> None:
    out = tmp_path / "cut.mp4"

    def interrupt(k: int) -> None:
        if k == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        render_video(exp10, out, size=SIZE, workers=2, on_frame=interrupt)
    assert list(tmp_path.iterdir()) == []
    assert render_workers_of(os.getpid()) == [], "the rendering processes were stopped"


def render_workers_of(parent: int) -> list[int]:
    """Process ids of the rendering processes (:data:`~mhbp.view.pool.WORKER_CODE`) whose parent is ``parent``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmdline = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, IndexError, ValueError):
            continue
        if ppid == parent and WORKER_CODE.encode() in cmdline:
            found.append(int(entry.name))
    return found


def test_gif_preview(exp10, tmp_path) -> None:
    out = tmp_path / "preview.gif"
    result = render_video(exp10, out, size=(96, 72), gif=True)
    assert out.read_bytes()[:6] == b"GIF89a" and result.frames == 100
    assert decode(out).shape[0] == 100


def test_cli_renders_a_shipped_log_by_experiment_name(tmp_path) -> None:
    out = tmp_path / "baseline.mp4"
    result = invoke("render", "baseline", "-o", out, "--to", "1.5", "--size", "64x48", "--speed", "0.5", "-q")
    assert result.code == 0, result.output
    assert "wrote" in result.output and "90 frames" in result.output
    assert decode(out).shape == (90, 48, 64, 3)  # 1.5 s in slow motion: 3 s of video at 30 fps


@pytest.mark.parametrize(("args", "needle"), [
    (["--size", "65x48"], "--size 65x48: H.264 needs an even width and height"),
    (["--camera", "nope"], "--camera 'nope': the body has no such camera"),
    (["--from", "99"], "--from 99 s is not before the end of the run"),
])
def test_cli_bad_input_is_one_line_and_no_file(tmp_path, args: list[str], needle: str) -> None:
    out = tmp_path / "x.mp4"
    result = run("render", "baseline", "-o", out, "-q", *args)  # refused before any simulation: no Neo4j needed
    assert result.code == 2 and needle in result.one_error_line(), result.err
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_during_a_render_leaves_no_file(tmp_path) -> None:
    """A real SIGINT to a running 'mhbp render' while ffmpeg writes: exit 130, nothing left behind."""
    out = tmp_path / "long.mp4"
    partial = tmp_path / ".long.mp4.partial"
    with spawn("render", "experiment-10", "-o", out, "--size", "64x48", "-q") as child:
        # the output is claimed (an empty partial) from the start; bytes in it: the encoder has started writing
        child.wait_for(lambda: partial.exists() and partial.stat().st_size > 0, "partial video")
        child.interrupt()
        result = child.finish()
    assert result.code == 130, result.err
    assert f"interrupted: nothing written to {out}" in result.err
    assert list(tmp_path.iterdir()) == []
