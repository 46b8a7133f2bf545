"""Babbling Engine (thesis 3.3.3, fig. 32, table 13; experiments 5, 7, 8, 10).

``babbling.mode = "repeat"`` (baseline): one enabled micro-action, its parameters drawn once,
repeated n times, n in ``[min_repeat, max_repeat]`` — a sequence that explores one variable.

``babbling.mode = "in_out"`` (experiment 7): an ``out`` babble repeats one micro-action on one
motor with fresh random values each time; an ``in`` babble combines different perception
micro-actions (different motors and sensors). The agent asks for an ``in`` babble to perceive
more when the Decision Engine cannot decide (experiment 8), and for ``size`` extra perceptions
each cycle (experiment 5).

Which micro-actions: ``micro_actions.enabled``; motors: ``out_motors`` for ``out`` calls and
``in_motors`` for perceptions (empty = all). The micro-action to babble is drawn with weight
``babbling.in_weight`` for each ``in`` micro-action and 1 for each ``out`` one. Perceptions take
``perception.focus`` motors first.

Parameter values this project draws (the thesis wrote ``random.random()``):
``function_0002`` position uniform over the joint range widened by ``OVERSHOOT`` of its width on
each side (so babbling sometimes hurts), multiplier 1; ``function_0007`` delta uniform in
``±micro_actions.relative_step``; ``function_0004`` seconds uniform in ``[0, 2·wait_seconds]``;
``function_0001`` a fixed text. Values are concrete numbers, so replaying an Action repeats it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mhbp.actions.macro import direction_of
from mhbp.actions.specs import MICRO_ACTIONS
from mhbp.engines.base import EngineContext
from mhbp.errors import ConfigError, did_you_mean
from recorders.events import Event, MacroActionCreated, MicroCall

OVERSHOOT = 0.15
"""Share of a joint's range that babbled absolute positions may overshoot on each side."""
MODES = ("repeat", "in_out")


class BabblingEngine:
    """Makes babble macro-actions from single micro-actions."""

    name = "babbling"

    def __init__(self, ctx: EngineContext) -> None:
        self.ctx = ctx
        self.config = ctx.config
        b = self.config.babbling
        if b.mode not in MODES:
            raise ConfigError(f"babbling.mode = {b.mode!r} is not a babbling mode{did_you_mean(b.mode, MODES)}; use one of {', '.join(MODES)}")
        if not 1 <= b.min_repeat <= b.max_repeat:
            raise ConfigError(f"babbling.min_repeat {b.min_repeat} and max_repeat {b.max_repeat} must satisfy 1 <= min <= max")
        m = self.config.micro_actions
        self.specs = {name: MICRO_ACTIONS.get(name) for name in m.enabled}
        motors = list(ctx.body.motors)
        self.out_motors = _restrict(motors, m.out_motors, "micro_actions.out_motors")
        self.in_motors = _restrict(motors, m.in_motors, "micro_actions.in_motors")
        focus = _restrict(motors, self.config.perception.focus, "perception.focus") if self.config.perception.focus else []
        self.focus = [name for name in focus if name in self.in_motors]
        self.sensors = _sensor_names(ctx.body)

    # ------------------------------------------------------------------ public
    def babble(self, now_ns: int, direction: str | None = None, size: int | None = None) -> list[Event]:
        """One babble as ``[MacroActionCreated]`` (``[]`` if nothing is enabled for ``direction``).

        ``direction``: ``None`` (draw a micro-action among all enabled), ``"in"`` or ``"out"``.
        ``size``: number of calls instead of a drawn n."""
        rng = self.ctx.rng
        b = self.config.babbling
        function = self._draw_function(direction)
        if function is None:
            return []
        n = int(size) if size is not None else int(rng.integers(b.min_repeat, b.max_repeat + 1))
        n = max(1, n)
        spec = self.specs[function]
        if spec.direction == "in" and (b.mode == "in_out" or direction == "in"):
            calls = self._perceptions(function, n)
        elif b.mode == "in_out":
            motor = self._draw_motor(spec)
            calls = [MicroCall(function, self._params(function, motor)) for _ in range(n)]
        else:
            call = MicroCall(function, self._params(function, self._draw_motor(spec)))
            calls = [call] * n
        if not calls:
            return []
        return [
            MacroActionCreated(
                t_ns=now_ns,
                action_id=self.ctx.ids.next(),
                engine=self.name,
                calls=tuple(calls),
                direction=direction_of(calls),
            )
        ]

    # ------------------------------------------------------------------ drawing
    def _usable(self, function: str) -> bool:
        spec = self.specs[function]
        roles = {p.role for p in spec.params}
        if "motor" in roles:
            return bool(self.in_motors if spec.direction == "in" else self.out_motors)
        if "sensor" in roles:
            return bool(self.sensors)
        return True

    def _draw_function(self, direction: str | None) -> str | None:
        names = [f for f in self.config.micro_actions.enabled if (direction is None or self.specs[f].direction == direction) and self._usable(f)]
        if not names:
            return None
        weights = np.array([self.config.babbling.in_weight if self.specs[f].direction == "in" else 1.0 for f in names], dtype=float)
        if weights.sum() <= 0:
            weights = np.ones(len(names))
        return names[int(self.ctx.rng.choice(len(names), p=weights / weights.sum()))]

    def _draw_motor(self, spec: Any) -> str | None:
        if not any(p.role == "motor" for p in spec.params):
            return None
        pool = self.in_motors if spec.direction == "in" else self.out_motors
        return pool[int(self.ctx.rng.integers(len(pool)))]

    def _perceptions(self, first: str, n: int) -> list[MicroCall]:
        """``n`` different perceptions: the first with ``first``, then any enabled ``in`` micro-action."""
        rng = self.ctx.rng
        rest = [m for m in self.in_motors if m not in self.focus]
        motors = list(self.focus) + [rest[i] for i in rng.permutation(len(rest))]
        sensors = [self.sensors[i] for i in rng.permutation(len(self.sensors))]
        calls: list[MicroCall] = []
        for k in range(n):
            function = first if k == 0 else self._draw_function("in")
            if function is None:
                break
            roles = {p.role for p in self.specs[function].params}
            if "motor" in roles:
                if not motors:
                    continue
                calls.append(MicroCall(function, {"motor": motors.pop(0)}))
            elif "sensor" in roles:
                if not sensors:
                    continue
                calls.append(MicroCall(function, {"sensor": sensors.pop(0)}))
            else:
                calls.append(MicroCall(function, {}))
        return calls

    def _params(self, function: str, motor: str | None) -> dict[str, Any]:
        rng = self.ctx.rng
        m = self.config.micro_actions
        if function == "function_0002":
            lo, hi = self.ctx.body.ranges[motor]
            over = OVERSHOOT * (hi - lo)
            return {"motor": motor, "position": float(rng.uniform(lo - over, hi + over)), "multiplier": 1.0}
        if function == "function_0007":
            return {"motor": motor, "delta": float(rng.uniform(-m.relative_step, m.relative_step))}
        if function == "function_0004":
            return {"seconds": float(rng.uniform(0.0, 2.0 * m.wait_seconds))}
        if function == "function_0001":
            return {"text": "babbling"}
        if function == "function_0005":
            return {"motor": motor}
        if function == "function_0003":
            return {"sensor": self.sensors[int(rng.integers(len(self.sensors)))]}
        return {}  # function_0006 and any parameterless micro-action


def _restrict(motors: list[str], allowed: tuple[str, ...], field: str) -> list[str]:
    """``allowed`` (in the body's motor order) or all motors when empty; unknown names are refused."""
    if not allowed:
        return motors
    for name in allowed:
        if name not in motors:
            raise ConfigError(f"{field}: the body has no motor {name!r}{did_you_mean(name, motors)}")
    return [m for m in motors if m in set(allowed)]


def _sensor_names(body: Any) -> list[str]:
    """Sensor devices babbling may read: every named sensor except cameras (rendering is slow and
    needs an OpenGL backend; a macro-action from elsewhere may still read one)."""
    inner = getattr(body, "body", None)
    sensors = getattr(inner, "sensors", None) if inner is not None else getattr(body, "sensors", None)
    if not sensors:
        return []
    return sorted(name for name, info in sensors.items() if getattr(info, "kind", "") != "camera")
