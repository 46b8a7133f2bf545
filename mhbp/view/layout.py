"""The Foxglove layout shipped in ``mhbp/view/foxglove-layout.json`` (:data:`mhbp.paths.FOXGLOVE_LAYOUT`), built with the SDK's layout model.

Left: a 3D panel on the ``world`` frame with the body's scene and transforms. Right, from top:
a plot of the rewards (each one, and the running sum), a plot of the Decision Engine's cycles
(outcome code, best path value), and the log panel on ``/mhbp/log``. Import it in Foxglove
(Layouts → Import from file) and open an export (or connect to a live recording).
"""

from __future__ import annotations

import json
from pathlib import Path

from mhbp.paths import FOXGLOVE_LAYOUT

LAYOUT_PATH = FOXGLOVE_LAYOUT


def layout_json() -> str:
    """The layout as the JSON text Foxglove imports (stable: same text every time)."""
    # deferred: the foxglove SDK only when a layout is written
    import foxglove.layouts as fl

    three_d = fl.ThreeDeePanel(
        title="body",
        config=fl.ThreeDeeConfig(
            follow_tf="world",
            topics={"/scene": fl.BaseRendererSceneUpdateTopicSettings(visible=True)},
            camera_state=fl.ThreeDeeCameraState(distance=4.0, phi=70.0, theta_offset=-60.0,
                                                target=(0.0, 0.0, 0.8), perspective=True),
        ),
    )
    rewards = fl.PlotPanel(
        title="rewards",
        config=fl.PlotConfig(paths=[
            fl.PlotSeries(value="/mhbp/reward.value", label="reward", show_line=False),
            fl.PlotSeries(value="/mhbp/reward.cumulative", label="sum of rewards", line_interpolation="step"),
            fl.PlotSeries(value="/mhbp/tutor.value", label="tutor", show_line=False),
        ], show_legend=True),
    )
    decisions = fl.PlotPanel(
        title="decisions",
        config=fl.PlotConfig(paths=[
            fl.PlotSeries(value="/mhbp/decision.outcome_code", label="outcome (0 decide … 5 drift)", show_line=False),
            fl.PlotSeries(value="/mhbp/decision.best_value", label="best path value", show_line=False),
        ], show_legend=True),
    )
    log = fl.LogPanel(title="decision log", config=fl.LogConfig(topic_to_render="/mhbp/log", show_name=False))
    layout = fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=three_d),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction="column", items=[
            fl.SplitItem(content=rewards), fl.SplitItem(content=decisions), fl.SplitItem(content=log),
        ])),
    ]))

    return json.dumps(json.loads(layout.to_json()), indent=2, ensure_ascii=False) + "\n"


def write_layout(path: Path = LAYOUT_PATH) -> Path:
    path.write_text(layout_json())
    return path
