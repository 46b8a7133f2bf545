"""The micro-actions: named, documented functions with typed parameters (thesis fig. 30).

Each micro-action is ``in`` (a perception) or ``out`` (everything else, thesis experiment 7).
This module holds their definitions and the checks of a call's parameters that need no body;
:class:`mhbp.body.controller.Controller` checks motor and sensor names and runs them.

This project's definitions (the thesis defines 0001 and 0002; the rest are written down here):

* ``function_0001`` (out) — print a text: write ``text`` to the ``mhbp.body`` logger; the event
  carries it. Nothing moves.
* ``function_0002`` (out) — set ``motor`` to the absolute position ``position * multiplier``
  (radians). A command outside the joint range is clipped to it and is **pain**.
* ``function_0003`` (in) — read the sensor device ``sensor``: one perception per value
  (``Gps.x``, ``InertialUnit.w`` …); a camera gives the mean grey intensity (0…1) of each cell of
  a small grid (``LeftEye.r0c1``), never the raw image.
* ``function_0004`` (out) — do nothing for ``seconds`` of simulation (the passive action), on top
  of the micro-action's own time slice.
* ``function_0005`` (in) — perceive ``motor``'s position: the position the controller
  remembers for it (the last position it set; thesis proprioception), not a measurement.
* ``function_0006`` (out) — set every motor to its default position (and remember it).
* ``function_0007`` (out) — move ``motor`` by ``delta`` relative to its remembered position,
  clipped to the range (pain when outside). With ``micro_actions.f0007_keeps_position = False``
  (the thesis bug) the remembered position is *not* updated; with ``f0007_perceives`` the call
  also perceives the motor as ``function_0005`` does.

Parameter values are JSON literals or a random spec ``{"random": "uniform", "low": a, "high":
b}`` (numbers only), drawn from the executing engine's generator when the call runs. Numbers must
be finite with ``|x| <= 1e6``; ``seconds`` lies in ``[0, 60]``; ``text`` has at most 1000 characters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from mhbp.errors import MicroActionError, RegistryError, did_you_mean
from mhbp.registry import Registry

if TYPE_CHECKING:
    from mhbp.config.model import RunConfig

MAX_ABS = 1e6
MAX_SECONDS = 60.0
MAX_TEXT = 1000
_REQUIRED = object()


@dataclass(frozen=True)
class ParamSpec:
    """One typed parameter of a micro-action."""

    name: str
    type: type
    """``str`` or ``float``."""
    doc: str
    default: Any = _REQUIRED
    """A value, ``_REQUIRED``, or the name of a ``micro_actions`` config field (``"config:field"``)."""
    role: str = ""
    """``motor`` or ``sensor`` when the value must name one of the body's motors or sensors."""

    @property
    def required(self) -> bool:
        return self.default is _REQUIRED


@dataclass(frozen=True)
class MicroActionSpec:
    """A micro-action: its name, direction (``in``/``out``), parameters and meaning."""

    name: str
    direction: str
    params: tuple[ParamSpec, ...]
    doc: str

    def param(self, name: str) -> ParamSpec | None:
        return next((p for p in self.params if p.name == name), None)


MICRO_ACTIONS: Registry[MicroActionSpec] = Registry("micro-action")

_MOTOR = ParamSpec("motor", str, "motor (joint) name, e.g. RArmEly", role="motor")
for _spec in (
    MicroActionSpec("function_0001", "out", (ParamSpec("text", str, "text to print"),),
                    "Print a text (to the mhbp.body logger and the event); nothing moves."),
    MicroActionSpec("function_0002", "out", (
        _MOTOR,
        ParamSpec("position", float, "target position in radians (metres for a slide joint)"),
        ParamSpec("multiplier", float, "the position is multiplied by this", default=1.0),
    ), "Set a motor to the absolute position position*multiplier; outside the range: clipped, pain."),
    MicroActionSpec("function_0003", "in", (
        ParamSpec("sensor", str, "sensor device name, e.g. Gps or LeftEye", role="sensor"),
    ), "Read a sensor device: one perception per value; a camera as a grid of mean intensities."),
    MicroActionSpec("function_0004", "out", (
        ParamSpec("seconds", float, "simulated seconds to wait, 0..60", default="config:wait_seconds"),
    ), "Do nothing for a while (the passive action)."),
    MicroActionSpec("function_0005", "in", (_MOTOR,),
                    "Perceive a motor's position: the position the controller remembers for it."),
    MicroActionSpec("function_0006", "out", (), "Set all motors to their default position."),
    MicroActionSpec("function_0007", "out", (
        _MOTOR,
        ParamSpec("delta", float, "radians to add to the remembered position"),
    ), "Move a motor relative to its remembered position; outside the range: clipped, pain."),
):
    MICRO_ACTIONS.register(_spec.name, _spec)


def spec_of(function: str, where: str = "") -> MicroActionSpec:
    """The spec of ``function``; unknown names are a :class:`MicroActionError`."""
    try:
        return MICRO_ACTIONS.get(function)
    except RegistryError as exc:
        raise MicroActionError(f"{where}{exc.message}") from None


def is_random_spec(value: Any) -> bool:
    return isinstance(value, Mapping) and "random" in value


def check_params(spec: MicroActionSpec, params: Mapping[str, Any], where: str) -> None:
    """Refuse unknown, missing, wrongly typed or out-of-bounds parameters (no body needed)."""
    if not isinstance(params, Mapping):
        raise MicroActionError(f"{where}params must be an object, got {type(params).__name__}")
    known = [p.name for p in spec.params]
    for key in params:
        if spec.param(key) is None:
            raise MicroActionError(
                f"{where}{spec.name} has no parameter '{key}'{did_you_mean(str(key), known)}; "
                f"its parameters: {', '.join(known) or 'none'}"
            )
    for p in spec.params:
        if p.name not in params:
            if p.required:
                raise MicroActionError(f"{where}{spec.name} needs parameter '{p.name}' ({p.doc})")
            continue
        value = params[p.name]
        at = f"{where}{spec.name}.{p.name}"
        if p.type is float and is_random_spec(value):
            _check_random(value, p, at)
        else:
            _check_value(value, p, at)


def resolve(spec: MicroActionSpec, params: Mapping[str, Any], rng: np.random.Generator,
            config: RunConfig, where: str = "") -> dict[str, Any]:
    """Parameters with defaults filled in and random specs drawn from ``rng`` (in parameter order)."""
    check_params(spec, params, where)
    out: dict[str, Any] = {}
    for p in spec.params:
        if p.name in params:
            value = params[p.name]
            if p.type is float and is_random_spec(value):
                value = float(rng.uniform(float(value["low"]), float(value["high"])))
        elif isinstance(p.default, str) and p.default.startswith("config:"):
            value = getattr(config.micro_actions, p.default.removeprefix("config:"))
        else:
            value = p.default
        out[p.name] = float(value) if p.type is float else value
        _check_value(out[p.name], p, f"{where}{spec.name}.{p.name}")
    return out


def _check_value(value: Any, p: ParamSpec, at: str) -> None:
    if p.type is str:
        if not isinstance(value, str):
            raise MicroActionError(f"{at} must be a string, got {value!r}")
        if p.name == "text" and len(value) > MAX_TEXT:
            raise MicroActionError(f"{at} is {len(value)} characters long; at most {MAX_TEXT}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MicroActionError(
            f"{at} must be a number or a random spec {{\"random\": \"uniform\", \"low\": a, \"high\": b}}, "
            f"got {value!r}"
        )
    if not math.isfinite(value) or abs(value) > MAX_ABS:
        raise MicroActionError(f"{at} must be a finite number with |x| <= {MAX_ABS:g}, got {value!r}")
    if p.name == "seconds" and not 0.0 <= value <= MAX_SECONDS:
        raise MicroActionError(f"{at} must lie in [0, {MAX_SECONDS:g}] seconds, got {value!r}")


def _check_random(value: Mapping[str, Any], p: ParamSpec, at: str) -> None:
    if set(value) != {"random", "low", "high"} or value["random"] != "uniform":
        raise MicroActionError(
            f"{at}: random spec must be exactly {{\"random\": \"uniform\", \"low\": a, \"high\": b}}, got {dict(value)!r}"
        )
    _check_value(value["low"], p, f"{at}.low")
    _check_value(value["high"], p, f"{at}.high")
    if value["low"] > value["high"]:
        raise MicroActionError(f"{at}: random spec low {value['low']!r} is above high {value['high']!r}")
