"""Seeing a run: re-simulate a log into per-frame poses, then render a video, export a Foxglove
MCAP, or serve a live Foxglove view of a recording.

* :mod:`mhbp.view.frames` — frame times and the re-simulation of a log (poses at every frame);
* :mod:`mhbp.view.overlay` — what the video's text overlay says at a simulation instant (from events);
* :mod:`mhbp.view.video` — offscreen rendering of the frames into H.264 MP4 or an animated GIF;
* :mod:`mhbp.view.pool` — the frames drawn by several processes at once, the same for any number;
* :mod:`mhbp.view.progress` — progress bars (lines when piped) and how a signal stops a render;
* :mod:`mhbp.view.target` — checking where a video or export goes, before the re-simulation;
* :mod:`mhbp.view.gl` — importing MuJoCo with a clear error for an unknown ``MUJOCO_GL``;
* :mod:`mhbp.view.scene` — a MuJoCo model as Foxglove transforms and scene primitives;
* :mod:`mhbp.view.foxglove` — the Foxglove topics (well-known schemas) and the MCAP export;
* :mod:`mhbp.view.live` — the same topics served live over the Foxglove SDK's WebSocket server.
"""
