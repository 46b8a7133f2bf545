"""``mhbp body info | render | source`` through the body command group."""

from __future__ import annotations

import json
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from mhbp.cli.body import body_app
from mhbp.errors import BodyError, MicroActionError
from tests.harness import console, invoke, run

pytestmark = pytest.mark.mujoco  # the body commands load the model



def test_info_lists_the_26_joints_with_ranges() -> None:
    result = invoke("info", app=body_app)
    assert result.code == 0, result.output
    assert "joints (26 motors):" in result.output
    joint_lines = [line for line in result.output.splitlines() if " hinge " in line]
    assert len(joint_lines) == 26
    assert any(line.split()[0] == "RArmElx" and "[-2.350, +0.000]" in line for line in joint_lines)
    assert "InertialUnit" in result.output and "LeftEye" in result.output


def test_info_of_a_missing_body_is_one_clear_error(tmp_path: Path) -> None:
    result = invoke("info", "--body", str(tmp_path / "x.xml"), app=body_app)
    assert result.code == BodyError.exit_code and "not found" in result.one_error_line()


def _read_png(path: Path) -> np.ndarray:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    idat = data[data.index(b"IDAT") + 4: data.index(b"IEND") - 8]
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(height, 1 + width * 3)
    return raw[:, 1:].reshape(height, width, 3)


def test_render_writes_a_picture_of_the_body(tmp_path: Path) -> None:
    out = tmp_path / "pose.png"
    result = invoke("render", "-o", str(out), "--width", "160", "--height", "120", app=body_app)
    assert result.code == 0, result.output
    rgb = _read_png(out)
    assert rgb.shape == (120, 160, 3)
    # the orange shell of the body is in the middle of the picture, not at its border
    orange = (rgb[..., 0] > 150) & (rgb[..., 1] > 70) & (rgb[..., 1] < 170) & (rgb[..., 2] < 80)
    assert orange[30:90, 50:110].sum() > 50
    assert orange[:10].sum() == 0


def test_render_refuses_a_picture_larger_than_the_buffer(tmp_path: Path) -> None:
    out = tmp_path / "big.png"
    result = invoke("render", "-o", str(out), "--width", "5000", "--height", "100", app=body_app)
    assert result.code == BodyError.exit_code and result.one_error_line().startswith("error: ")
    assert not out.exists()


def test_source_prints_the_fig16_form(tmp_path: Path) -> None:
    path = tmp_path / "macro.json"
    path.write_text(json.dumps([{"enabled": True, "function": "function_0002",
                                 "params": {"motor": "RArmEly", "position": 0.5, "multiplier": 4}}]))
    result = invoke("source", str(path), app=body_app)
    assert result.code == 0, result.output
    assert result.output.splitlines() == [
        "# 1 call(s), direction out", 'motor = "RArmEly"', "position = 0.5", "multiplier = 4",
        "self.function_0002(motor, position, multiplier)",
    ]


def test_source_of_bad_json_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "macro.json"
    path.write_text(json.dumps([{"function": "function_0002", "params": {"motor": "RArmEly", "position": "x"}}]))
    result = invoke("source", str(path), app=body_app)
    assert result.code == MicroActionError.exit_code and result.one_error_line().startswith("error: ")
    assert result.out == ""


@pytest.mark.parametrize("command", [["--help"], ["info", "--help"], ["render", "--help"], ["source", "--help"]])
def test_every_body_command_has_help(command: list[str]) -> None:
    result = invoke(*command, app=body_app)
    assert result.code == 0 and len(result.output) > 100


def test_real_entry_point_lists_26_joints() -> None:
    result = run("body", "info")
    assert result.code == 0, result.err
    assert sum(1 for line in result.out.splitlines() if " hinge " in line) == 26


def test_without_offscreen_gl_render_is_one_clear_error(tmp_path: Path) -> None:
    out = tmp_path / "pose.png"
    # OSMesa refuses to load when PyOpenGL is told to use another platform: no usable GL (a fresh
    # interpreter, as MuJoCo reads MUJOCO_GL when it is imported)
    result = console("body", "render", "-o", out, env={"MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "glx"})
    assert result.code == 2
    assert result.err.startswith("error: no offscreen OpenGL") and "libosmesa6" in result.err
    assert len(result.err.strip().splitlines()) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_render_after_a_macro_shows_the_moved_body(tmp_path: Path) -> None:
    macro = tmp_path / "raise.json"
    macro.write_text(json.dumps([{"function": "function_0002", "params": {"motor": "RArmShx", "position": -1.5}}]))
    plain, raised = tmp_path / "plain.png", tmp_path / "raised.png"
    size = ["--width", "160", "--height", "120", "--seconds", "1"]
    assert invoke("render", "-o", str(plain), *size, app=body_app).code == 0
    result = invoke("render", "-o", str(raised), "--macro", str(macro), *size, app=body_app)
    assert result.code == 0, result.output
    assert "t=1.25 s" in result.output
    a, b = _read_png(plain), _read_png(raised)
    assert (a != b).any(axis=2).sum() > 100  # the arm moved in the picture


def test_render_with_a_bad_macro_writes_nothing(tmp_path: Path) -> None:
    macro = tmp_path / "bad.json"
    macro.write_text(json.dumps([{"function": "function_0002", "params": {"motor": "RArmShoulder", "position": 1}}]))
    out = tmp_path / "pose.png"
    result = invoke("render", "-o", str(out), "--macro", str(macro), app=body_app)
    assert result.code == MicroActionError.exit_code and "RArmShoulder" in result.one_error_line()
    assert not out.exists()
