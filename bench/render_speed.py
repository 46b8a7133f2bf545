"""Speed of seeing a run: re-simulation, offscreen rendering, MP4 encoding, and the Foxglove export's size.

For one shipped log (default experiment-10), in this one process and side by side:

* the plain replay (``mhbp replay``'s check) against the re-simulation that keeps frames (the same
  replay with a per-physics-step observer: the controller then steps one step at a time);
* rendering the frames offscreen (OSMesa/EGL, overlay on) at each ``--sizes``, without encoding,
  against rendering and encoding them to H.264 MP4 (what ``mhbp render`` does): frames per wall second;
* the Foxglove export of the whole run at 30 Hz: wall time and bytes per simulated minute.

    .venv/bin/python bench/render_speed.py [--log experiment-10] [--to 10] [--sizes 320x240,640x480] [--json]

With ``--json`` the last line is one JSON object with every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log", default="experiment-10", help="shipped experiment name or .mcap path")
    parser.add_argument("--to", type=float, default=10.0, help="simulated seconds of the run to render (from 0)")
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--sizes", default="320x240,640x480")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from mhbp.replay.run import replay, resolve_log
    from mhbp.view.foxglove import export_foxglove
    from mhbp.view.frames import resimulate
    from mhbp.view.video import frame_pictures, parse_size, render_video

    path = resolve_log(args.log)
    out: dict = {"log": str(path), "window_s": args.to, "fps": args.fps, "gl": os.environ.get("MUJOCO_GL", "auto")}
    t0 = time.perf_counter()
    replayed = replay(path)  # no graph: a replay, a render and an export need no Neo4j
    out["replay_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    resim = resimulate(path, fps=args.fps, t_to=args.to)
    out["resim_s"] = time.perf_counter() - t0
    out["resim_over_replay"] = out["resim_s"] / out["replay_s"]
    out["frames"] = resim.frames
    run_s = replayed.events[-1].t_ns / 1e9
    print(f"log {path.name}: run {run_s:.1f} s simulated; {resim.frames} frames of its first {args.to:g} s at {args.fps:g} fps")
    print(f"replay {out['replay_s']:.2f} s, re-simulation keeping frames {out['resim_s']:.2f} s "
          f"(ratio {out['resim_over_replay']:.2f})")
    print(f"{'size':>9}  {'render fps':>10}  {'render+mp4 fps':>14}  {'mp4 / render':>12}  {'kB':>6}")
    out["sizes"] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for text in args.sizes.split(","):
            size = parse_size(text)
            t0 = time.perf_counter()
            for _ in frame_pictures(resim, size):
                pass
            render = resim.frames / (time.perf_counter() - t0)
            video = Path(tmp) / f"{text}.mp4"
            t0 = time.perf_counter()
            render_video(resim, video, size=size)
            encode = resim.frames / (time.perf_counter() - t0)
            out["sizes"][text] = {"render_fps": render, "render_mp4_fps": encode,
                                  "mp4_over_render": render / encode, "mp4_bytes": video.stat().st_size}
            print(f"{text:>9}  {render:>10.1f}  {encode:>14.1f}  {render / encode:>12.2f}  {video.stat().st_size / 1e3:>6.0f}")
        whole = resimulate(path, fps=30.0)
        mcap = Path(tmp) / "view.mcap"
        t0 = time.perf_counter()
        result = export_foxglove(whole, mcap)
        out["export_s"] = time.perf_counter() - t0
        out["export_bytes"] = result.bytes
        out["export_sim_s"] = result.sim_seconds
        out["export_bytes_per_sim_minute"] = result.bytes / result.sim_seconds * 60
        print(f"foxglove export of all {result.sim_seconds:.1f} s at 30 Hz ({whole.body.model.nbody - 1} bodies): "
              f"{result.bytes / 1e3:.0f} kB in {out['export_s']:.2f} s = "
              f"{out['export_bytes_per_sim_minute'] / 1e6:.2f} MB per simulated minute")
    if args.json:
        print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
