"""The Foxglove layout shipped in ``mhbp/view/foxglove-layout.json`` (:data:`mhbp.paths.FOXGLOVE_LAYOUT`), built with the SDK's layout model.

Left: a 3D panel on the ``world`` frame with the body's scene and transforms, and below it two
Publish panels, "reward +10" and "penalty -10", that send a tutor reward on
:data:`TUTOR_TOPIC` to a live recording (``record --foxglove --tutor human``; the
message can be edited in the panel's settings: value within ±1000, a note of up to 200
characters). Right, from top: a plot of the rewards (each one, and the running sum), a plot of
the Decision Engine's cycles (outcome code, best path value), and the log panel on ``/mhbp/log``.
Import it in Foxglove (Layouts → Import from file) and open an export (or connect to a live recording).
"""

from __future__ import annotations

import json
from pathlib import Path

from mhbp.paths import FOXGLOVE_LAYOUT

LAYOUT_PATH = FOXGLOVE_LAYOUT
TUTOR_TOPIC = "/mhbp/tutor/reward"
"""Where a Foxglove client (the Publish panels) publishes a tutor reward, as JSON, to a live recording."""
TUTOR_SCHEMA = "mhbp.TutorReward"


def publish_panel(title: str, value: float, note: str, color: str) -> object:
    """A Publish panel that sends one tutor reward (``value``, ``note``) on :data:`TUTOR_TOPIC`."""
    # deferred: the foxglove SDK only when a layout is written
    import foxglove.layouts as fl

    message = json.dumps({"type": "reward", "value": value, "note": note})
    return fl.PublishPanel(title=title, config=fl.PublishConfig(
        topic_name=TUTOR_TOPIC, datatype=TUTOR_SCHEMA, button_text=title, button_color=color,
        button_tooltip=f"send {message} to the recording's tutor", advanced_view=False, value=message,
    ))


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
    tutor = fl.SplitContainer(direction="row", items=[
        fl.SplitItem(content=publish_panel("reward +10", 10, "from Foxglove", "#2e7d32")),
        fl.SplitItem(content=publish_panel("penalty -10", -10, "from Foxglove", "#c62828")),
    ])
    layout = fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=fl.SplitContainer(direction="column", items=[
            fl.SplitItem(proportion=6, content=three_d), fl.SplitItem(proportion=1, content=tutor),
        ])),
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction="column", items=[
            fl.SplitItem(content=rewards), fl.SplitItem(content=decisions), fl.SplitItem(content=log),
        ])),
    ]))

    return json.dumps(json.loads(layout.to_json()), indent=2, ensure_ascii=False) + "\n"


def write_layout(path: Path = LAYOUT_PATH) -> Path:
    path.write_text(layout_json())
    return path
