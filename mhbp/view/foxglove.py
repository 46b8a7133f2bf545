"""The Foxglove topics of a run, and ``mhbp export foxglove``: a log → an MCAP Foxglove opens.

Topics (the same for the export and the live view, :mod:`mhbp.view.live`):

=================  =========================  ================================================
topic              schema                     what
=================  =========================  ================================================
``/tf``            ``foxglove.FrameTransforms``  every body's world pose, at every frame (≥ 30 Hz)
``/scene``         ``foxglove.SceneUpdate``   the geoms as primitives on their bodies' frames
                                              (at the start and every ``SCENE_EVERY_S`` seconds)
``/mhbp/log``      ``foxglove.Log``           one line per macro-action, decision, reward,
                                              painful move, refused input, start and end
``/mhbp/reward``   ``mhbp.Reward`` (JSON)     ``value``, ``cumulative``, ``source``, ``reward_id``
``/mhbp/decision`` ``mhbp.Decision`` (JSON)   ``cycle``, ``outcome``, ``outcome_code``, ``decided``,
                                              ``best_value``, ``candidates``, ``similar_states``
``/mhbp/tutor``    ``mhbp.TutorInput`` (JSON)  the tutor's rewards and refused messages
=================  =========================  ================================================

A live view (:mod:`mhbp.view.live`) also takes rewards a client publishes on ``/mhbp/tutor/reward``.

The Foxglove types are the SDK's well-known schemas (protobuf, as the SDK encodes them); the
three number topics are JSON with a JSON Schema each (:data:`JSON_SCHEMAS`), so Foxglove's Plot
panel can draw e.g. ``/mhbp/reward.cumulative``. Message times are simulation time (ns).
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco

from mhbp.errors import ViewError
from mhbp.outputs import hidden_partial
from recorders.events import (
    DecisionMade,
    Event,
    FeedbackGiven,
    InputRejected,
    MacroActionCreated,
    MicroActionExecuted,
    RunEnded,
    RunStarted,
)
from mhbp.view.overlay import describe_action
from mhbp.view.target import check_target, writing_error

SCENE_EVERY_S = 5.0
MIN_FPS = 30.0
OUTCOMES = ("decide", "brainstorm", "babble", "perceive", "nothing", "drift")
"""Decision outcomes in the order of ``outcome_code`` (an unknown outcome is -1)."""

_STAMP = {
    "type": "object",
    "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}},
    "required": ["sec", "nsec"],
    "additionalProperties": False,
}
JSON_SCHEMAS: dict[str, tuple[str, dict[str, Any]]] = {
    "/mhbp/reward": ("mhbp.Reward", {
        "title": "mhbp.Reward", "description": "A reward (or penalty, negative) of the run, with the running sum.",
        "type": "object",
        "properties": {
            "timestamp": _STAMP, "reward_id": {"type": "integer"}, "value": {"type": "number"},
            "cumulative": {"type": "number"}, "source": {"type": "string"}, "note": {"type": "string"},
        },
        "required": ["timestamp", "reward_id", "value", "cumulative", "source", "note"],
        "additionalProperties": False,
    }),
    "/mhbp/decision": ("mhbp.Decision", {
        "title": "mhbp.Decision", "description": "One Decision Engine cycle.",
        "type": "object",
        "properties": {
            "timestamp": _STAMP, "cycle": {"type": "integer"}, "state_id": {"type": "integer"},
            "outcome": {"type": "string"}, "outcome_code": {"type": "integer"}, "decided": {"type": "integer"},
            "best_value": {"type": ["number", "null"]}, "candidates": {"type": "integer"},
            "similar_states": {"type": "integer"}, "reason": {"type": "string"},
        },
        "required": ["timestamp", "cycle", "state_id", "outcome", "outcome_code", "decided", "best_value",
                     "candidates", "similar_states", "reason"],
        "additionalProperties": False,
    }),
    "/mhbp/tutor": ("mhbp.TutorInput", {
        "title": "mhbp.TutorInput", "description": "A tutor's reward (rejected = 0) or a refused tutor message (rejected = 1).",
        "type": "object",
        "properties": {
            "timestamp": _STAMP, "value": {"type": "number"}, "rejected": {"type": "integer"},
            "note": {"type": "string"},
        },
        "required": ["timestamp", "value", "rejected", "note"],
        "additionalProperties": False,
    }),
}


def _stamp(t_ns: int) -> dict[str, int]:
    return {"sec": t_ns // 1_000_000_000, "nsec": t_ns % 1_000_000_000}


@dataclass
class EventMessages:
    """Turns events into ``(topic, payload)``: JSON dicts for the number topics, ``(level, text)`` for the log."""

    cumulative: float = 0.0

    def of(self, event: Event) -> list[tuple[str, Any]]:
        t = event.t_ns
        out: list[tuple[str, Any]] = []
        if isinstance(event, RunStarted):
            out.append(("/mhbp/log", ("info", f"run {event.run_id}: experiment {event.experiment}, seed {event.seed}, body {event.body_name}")))
        elif isinstance(event, MacroActionCreated):
            out.append(("/mhbp/log", ("info", f"{event.engine} made macro-action {describe_action(event)}")))
        elif isinstance(event, MicroActionExecuted) and event.pain:
            out.append(("/mhbp/log", ("warning", f"pain: {event.function} {event.joint} commanded {event.commanded:+.3f}, "
                                                 f"clipped to {event.applied:+.3f}")))
        elif isinstance(event, FeedbackGiven):
            self.cumulative += event.value
            out.append(("/mhbp/reward", {"timestamp": _stamp(t), "reward_id": event.reward_id, "value": event.value,
                                         "cumulative": self.cumulative, "source": event.source, "note": event.note}))
            if event.source == "tutor":
                out.append(("/mhbp/tutor", {"timestamp": _stamp(t), "value": event.value, "rejected": 0, "note": event.note}))
            note = f" ({event.note})" if event.note else ""
            out.append(("/mhbp/log", ("info", f"reward {event.value:+g} from {event.source}{note}; sum {self.cumulative:+g}")))
        elif isinstance(event, InputRejected):
            out.append(("/mhbp/tutor", {"timestamp": _stamp(t), "value": 0.0, "rejected": 1, "note": event.reason}))
            out.append(("/mhbp/log", ("warning", f"tutor message refused ({event.size} bytes): {event.reason}")))
        elif isinstance(event, DecisionMade):
            code = OUTCOMES.index(event.outcome) if event.outcome in OUTCOMES else -1
            out.append(("/mhbp/decision", {
                "timestamp": _stamp(t), "cycle": event.cycle, "state_id": event.state_id, "outcome": event.outcome,
                "outcome_code": code, "decided": int(event.outcome == "decide"), "best_value": event.best_value,
                "candidates": len(event.candidates), "similar_states": len(event.similar_states), "reason": event.reason,
            }))
            best = "none" if event.best_value is None else f"{event.best_value:+.3f}"
            out.append(("/mhbp/log", ("info", f"decision cycle {event.cycle}: {event.outcome} (best {best}, "
                                              f"{len(event.candidates)} paths, {len(event.similar_states)} similar states) {event.reason}")))
        elif isinstance(event, RunEnded):
            out.append(("/mhbp/log", ("info", f"run ended: {event.reason}")))
        return out


class Topics:
    """The run's Foxglove channels in one SDK context (an MCAP file or a live server is its sink)."""

    def __init__(self, context: Any, model: mujoco.MjModel) -> None:
        # deferred: the foxglove SDK (also what view.scene imports) only for an export or a live view
        import foxglove
        from foxglove.channels import FrameTransformsChannel, LogChannel, SceneUpdateChannel
        from mhbp.view.scene import frame_names

        self.model = model
        self.names = frame_names(model)
        self.tf = FrameTransformsChannel("/tf", context=context)
        self.scene = SceneUpdateChannel("/scene", context=context)
        self.log = LogChannel("/mhbp/log", context=context)
        self.json = {
            topic: foxglove.Channel(topic, schema=foxglove.Schema(name=name, encoding="jsonschema",
                                                                 data=json.dumps(schema, sort_keys=True).encode()),
                                    message_encoding="json", context=context)
            for topic, (name, schema) in JSON_SCHEMAS.items()
        }
        self.messages = EventMessages()
        self._scene_due = 0

    def pose(self, data: mujoco.MjData, t_ns: int) -> None:
        """Publish every body's pose (``data`` with kinematics computed); the scene too when it is due."""
        # deferred: the foxglove SDK only for an export or a live view
        from mhbp.view.scene import scene_update, transforms

        if t_ns >= self._scene_due:
            self.scene.log(scene_update(self.model, t_ns, self.names), log_time=t_ns)
            self._scene_due = t_ns + round(SCENE_EVERY_S * 1e9)
        self.tf.log(transforms(self.model, data, t_ns, self.names), log_time=t_ns)

    def event(self, event: Event) -> None:
        # deferred: the foxglove SDK only for an export or a live view
        from foxglove import messages as fm

        # deferred: the foxglove SDK only for an export or a live view
        from mhbp.view.scene import timestamp

        for topic, payload in self.messages.of(event):
            if topic == "/mhbp/log":
                level, text = payload
                lv = fm.LogLevel.Warning if level == "warning" else fm.LogLevel.Info
                self.log.log(fm.Log(timestamp=timestamp(event.t_ns), level=lv, message=text, name="mhbp"), log_time=event.t_ns)
            else:
                self.json[topic].log(payload, log_time=event.t_ns)

    def close(self) -> None:
        for channel in (self.tf, self.scene, self.log, *self.json.values()):
            channel.close()


@dataclass
class ExportResult:
    path: Path
    frames: int
    events: int
    bytes: int
    sim_seconds: float


def export_foxglove(
    resim: Any,
    out: Path,
    *,
    on_frame: Callable[[int], None] | None = None,
) -> ExportResult:
    """Write ``resim`` (frames at ≥ 30 Hz) and its events to the MCAP ``out``, atomically."""
    # deferred: the foxglove SDK only for an export or a live view
    import foxglove

    # deferred: the foxglove SDK only for an export or a live view
    from mhbp.view.frames import pose_data

    if resim.clock.fps / resim.clock.speed < MIN_FPS:
        raise ViewError(f"{resim.clock.fps:g} frames per simulated second is below {MIN_FPS:g}",
                        hint="use --fps 30 or more")
    out = check_target(Path(out), example="view.mcap")
    partial = hidden_partial(out)  # claimed (created and locked) by the caller, or made here; written in place
    model = resim.body.model
    context = foxglove.Context()
    try:  # the partial is not unlinked first: the caller's claim holds its lock on this very file
        writer = foxglove.open_mcap(partial, allow_overwrite=True, context=context)
    except OSError as exc:
        raise writing_error(out, exc) from None
    done = False
    try:
        topics = Topics(context, model)
        data = mujoco.MjData(model)
        events = sorted(resim.events, key=lambda e: e.t_ns)  # stable: log order within an instant
        i = 0
        for k in range(resim.frames):
            t = resim.clock.time_of(k)
            while i < len(events) and events[i].t_ns <= t:
                topics.event(events[i])
                i += 1
            topics.pose(pose_data(model, resim.qpos[k], data), t)
            if on_frame is not None:
                on_frame(k)
        end = resim.clock.time_of(resim.clock.count)
        while i < len(events) and events[i].t_ns < end:
            topics.event(events[i])
            i += 1
        topics.close()
        writer.close()
        os.replace(partial, out)
        done = True
    except OSError as exc:
        raise writing_error(out, exc) from None
    finally:
        if not done:
            try:
                writer.close()
            except Exception:  # noqa: BLE001 - closing what failed; the first error is the one to report
                pass
            with contextlib.suppress(OSError):
                partial.unlink(missing_ok=True)
    return ExportResult(out, resim.frames, i, out.stat().st_size, resim.frames * resim.clock.speed / resim.clock.fps)
