"""Speed of seeing a run: a video of a shipped log, the way ``mhbp render`` makes it now against the
way it made it before, what one frame costs, and the Foxglove export's size.

For one shipped log (default experiment-10, 60 s) in one run, side by side:

* the re-simulation (once; every frame's pose), wall seconds;
* the previous path: the body's own look (``--quality high``: 4x multisampling, shadows,
  reflections), one process drawing and the encoder (x264 ``medium``) — over the first
  ``--before-to`` seconds (it is slow), as frames per wall second;
* the path of today's ``mhbp render``: ``--quality fast`` (no multisampling, shadows or
  reflections), ``--workers`` processes drawing (default one per core), x264 ``veryfast`` fed while
  the next frames are drawn — the whole window; and the same with one process, over the short window;
* what one 640x480 frame costs in CPU milliseconds, stage by stage, in one process (pose, scene
  update, render, overlay, readPixels — which holds the rasterizing that OpenGL defers until the
  pixels are read — and copy), for both looks; and the encoder's CPU per frame for both presets;
* unless ``--no-cli``: the real command, ``mhbp render LOG -o … -q``, end to end (imports,
  re-simulation, rendering, encoding), against the target of one wall second per simulated second,
  and the CPU seconds it took (with its rendering processes and ffmpeg) per core: on a busy machine
  the wall time says little, the CPU per core is about what an idle one would take;
* unless ``--no-export``: the Foxglove export of the whole run at 30 Hz (wall time, bytes per
  simulated minute).

The re-simulation needs no Neo4j (the graph is a sink a run asks for). Figures depend on the load:
the 1-minute load average is reported.

    .venv/bin/python bench/render_speed.py [--log experiment-10] [--to 60] [--before-to 10] [--size 640x480] [--json]

With ``--json`` the last line is one JSON object with every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed_video(resim, out: Path, *, size, quality: str, workers: int, frames: int | None = None) -> dict:
    """Render (the first ``frames`` of) ``resim`` to ``out``: wall seconds, frames per second, CPU ms a frame."""
    from mhbp.view.frames import Resim
    from mhbp.view.video import render_video

    if frames is not None and frames < resim.frames:
        resim = Resim(resim.path, resim.header, resim.events, resim.body, resim.clock,
                      resim.times_ns[:frames], resim.qpos[:frames], resim.notes)
    cpu0, child0, t0 = time.process_time(), _children_cpu(), time.perf_counter()
    render_video(resim, out, size=size, quality=quality, workers=workers)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - cpu0 + _children_cpu() - child0
    return {"quality": quality, "workers": workers, "frames": resim.frames, "wall_s": wall,
            "fps": resim.frames / wall, "cpu_ms_per_frame": 1000 * cpu / resim.frames,
            "mp4_bytes": out.stat().st_size}


def frame_costs(resim, size, quality: str, frames: int) -> dict:
    """CPU ms per frame and stage for ``frames`` frames drawn in this process."""
    from mhbp.view.pool import FrameDrawer
    import numpy as np

    from mhbp.view.video import plan_frames

    plan = plan_frames(resim, size, quality=quality)
    drawer = FrameDrawer(plan)
    out = np.empty((size[1], size[0], 3), dtype=np.uint8)
    try:
        for j in range(3):  # warm up: shaders, textures
            drawer.draw(j, out)
        costs: dict[str, float] = {}
        step = max(1, plan.frames // frames)
        picked = list(range(0, plan.frames, step))[:frames]
        for j in picked:
            drawer.draw(j, out, costs)
    finally:
        drawer.close()
    per = {stage: 1000 * seconds / len(picked) for stage, seconds in costs.items()}
    per["total"] = sum(per.values())
    return per


def encode_costs(resim, size, frames: int) -> dict:
    """CPU ms per frame of x264 (both presets) on ``frames`` real frames, fed from memory."""
    import imageio_ffmpeg

    from mhbp.view.video import MP4_CRF, X264_PRESETS, X264_THREADS, frame_pictures

    pictures = []
    for k, rgb in frame_pictures(resim, size, workers=1):
        pictures.append(rgb.tobytes())
        if len(pictures) >= frames:
            break
    raw = b"".join(pictures)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for quality, preset in sorted(X264_PRESETS.items()):
            cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo",
                   "-pix_fmt", "rgb24", "-s", f"{size[0]}x{size[1]}", "-r", "30", "-i", "-", "-an", "-c:v", "libx264",
                   "-preset", preset, "-crf", str(MP4_CRF), "-pix_fmt", "yuv420p", "-threads", str(X264_THREADS),
                   "-f", "mp4", str(Path(tmp) / "x.mp4")]
            child0 = _children_cpu()
            subprocess.run(cmd, input=raw, check=True)
            out[preset] = 1000 * (_children_cpu() - child0) / len(pictures)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log", default="experiment-10", help="shipped experiment name or .mcap path")
    parser.add_argument("--to", type=float, default=None, help="simulated seconds to render, from 0 (default: the whole run)")
    parser.add_argument("--before-to", type=float, default=10.0, help="simulated seconds for the slow previous path and one process")
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--workers", type=int, default=None, help="rendering processes of today's path (default: one per core)")
    parser.add_argument("--profile-frames", type=int, default=60, help="frames drawn in this process for the per-stage costs")
    parser.add_argument("--no-cli", action="store_true", help="skip timing the real 'mhbp render' command")
    parser.add_argument("--no-export", action="store_true", help="skip the Foxglove export")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from mhbp.replay.run import resolve_log
    from mhbp.view.foxglove import export_foxglove
    from mhbp.view.frames import resimulate
    from mhbp.view.pool import default_workers
    from mhbp.view.video import parse_size

    path = resolve_log(args.log)
    size = parse_size(args.size)
    workers = args.workers or default_workers()
    out: dict = {"log": str(path), "fps": args.fps, "size": args.size, "gl": os.environ.get("MUJOCO_GL", "auto"),
                 "cores": default_workers(), "load_1min_start": os.getloadavg()[0]}
    t0 = time.perf_counter()
    resim = resimulate(path, fps=args.fps, t_to=args.to)
    out["resim_s"] = time.perf_counter() - t0
    out["frames"] = resim.frames
    out["window_s"] = resim.frames / args.fps
    before_frames = min(resim.frames, round(args.before_to * args.fps))
    print(f"log {path.name}: {resim.frames} frames ({out['window_s']:.1f} s at {args.fps:g} fps, {args.size}); "
          f"re-simulation {out['resim_s']:.1f} s; {workers} rendering processes; load {out['load_1min_start']:.1f}")

    print("what a frame costs (CPU ms, one process):")
    out["frame_cost_ms"] = {}
    for quality in ("high", "fast"):
        costs = frame_costs(resim, size, quality, args.profile_frames)
        out["frame_cost_ms"][quality] = costs
        print(f"  {quality:>4}: " + ", ".join(f"{stage} {ms:.1f}" for stage, ms in costs.items()))
    out["encode_cpu_ms_per_frame"] = encode_costs(resim, size, min(120, resim.frames))
    print("  encode (x264, 2 threads): " + ", ".join(f"{p} {ms:.1f}" for p, ms in out["encode_cpu_ms_per_frame"].items()))

    with tempfile.TemporaryDirectory() as tmp:
        before = timed_video(resim, Path(tmp) / "before.mp4", size=size, quality="high", workers=1, frames=before_frames)
        one = timed_video(resim, Path(tmp) / "one.mp4", size=size, quality="fast", workers=1, frames=before_frames)
        now = timed_video(resim, Path(tmp) / "now.mp4", size=size, quality="fast", workers=workers)
        out.update(before=before, one_process=one, now=now)
        out["now_over_before"] = now["fps"] / before["fps"]
        out["parallel_over_one"] = now["fps"] / one["fps"]
        out["wall_per_sim_s"] = (out["resim_s"] + now["wall_s"]) / out["window_s"]
        print(f"{'path':<34} {'frames':>6} {'fps':>6} {'CPU ms/frame':>12}")
        for name, r in (("before: high, 1 process, medium", before), ("fast, 1 process, veryfast", one),
                        (f"now: fast, {workers} processes, veryfast", now)):
            print(f"{name:<34} {r['frames']:>6} {r['fps']:>6.1f} {r['cpu_ms_per_frame']:>12.1f}")
        print(f"now / before: {out['now_over_before']:.1f}x; {workers} processes / one: {out['parallel_over_one']:.2f}x; "
              f"re-simulation + rendering {out['resim_s'] + now['wall_s']:.1f} s for {out['window_s']:.0f} simulated s "
              f"({out['wall_per_sim_s']:.2f} wall s per simulated s)")

        if not args.no_cli:
            video = Path(tmp) / "cli.mp4"
            cmd = [str(Path(sys.executable).with_name("mhbp")), "render", str(path), "-o", str(video), "-q"]
            if args.to is not None:
                cmd += ["--to", str(args.to)]
            child0, t0 = _children_cpu(), time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            out["cli_s"] = time.perf_counter() - t0
            out["cli_cpu_s"] = _children_cpu() - child0  # the command, its rendering processes and ffmpeg
            out["cli_cpu_per_core_s"] = out["cli_cpu_s"] / out["cores"]
            out["cli_target_met"] = out["cli_s"] <= out["window_s"]
            print(f"'mhbp render {path.name} -o … -q': {out['cli_s']:.1f} s wall for {out['window_s']:.0f} simulated s "
                  f"(target ≤ {out['window_s']:.0f} s: {'met' if out['cli_target_met'] else 'not met'} at this load); "
                  f"{out['cli_cpu_s']:.1f} CPU s = {out['cli_cpu_per_core_s']:.1f} s on each of {out['cores']} idle cores")

        if not args.no_export:
            whole = resim if args.to is None and args.fps == 30.0 else resimulate(path, fps=30.0)
            mcap = Path(tmp) / "view.mcap"
            t0 = time.perf_counter()
            result = export_foxglove(whole, mcap)
            out["export_s"] = time.perf_counter() - t0
            out["export_bytes"] = result.bytes
            out["export_sim_s"] = result.sim_seconds
            out["export_bytes_per_sim_minute"] = result.bytes / result.sim_seconds * 60
            print(f"foxglove export of all {result.sim_seconds:.1f} s at 30 Hz: {result.bytes / 1e3:.0f} kB in "
                  f"{out['export_s']:.2f} s = {out['export_bytes_per_sim_minute'] / 1e6:.2f} MB per simulated minute")
    out["load_1min_end"] = os.getloadavg()[0]
    if args.json:
        print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
