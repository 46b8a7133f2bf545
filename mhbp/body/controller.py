"""The Agent Controller: runs micro-action calls on a body and turns what happens into events.

Timing: the model's timestep is set to ``run.timestep``; every executed call takes
``run.micro_action_seconds`` of simulation (rounded to whole steps) after its effect is applied;
``function_0004`` waits its ``seconds`` on top. ``time_ns`` counts whole steps times the step in
integer nanoseconds. Nothing reads the wall clock, so the same calls from the same seed give the
same bytes.

Driving: a motor with a position actuator gets its target as the actuator's control. A motor
with a torque actuator is driven by a PD loop, every physics step::

    torque = clip(kp * (target - q) - kd * qdot, ±gear * gain * max|ctrlrange|)
    kp = M0 * w**2,  kd = 2 * M0 * w,  w = 2*pi*PD_HZ

with ``M0`` the joint's diagonal inertia at the reference pose (``dof_M0``, armature included),
i.e. a critically damped response of about ``PD_HZ`` Hz, as strong as the motor allows. The loop
runs inside MuJoCo: at start the controller turns each torque actuator of its (in-memory) model
into that servo (fixed gain ``kp/gear``, affine bias ``-(kp·q + kd·qdot)/gear``, the old control
range as force range), so the target is the control and ``mj_step`` does the rest.

Memory: the controller remembers one position per motor — the last position it set (its default
at start). ``function_0005`` reports that memory; ``function_0007`` moves relative to it.

Pain: a commanded position outside the motor's range is clipped to the range and the
:class:`MicroActionExecuted` event has ``pain=True``. The controller does not create rewards.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from typing import Any

import mujoco
import numpy as np

from mhbp.body import perception
from mhbp.body.model import Body, JointInfo
from mhbp.actions.specs import MicroActionSpec, check_params, resolve, spec_of
from mhbp.config.model import RunConfig
from mhbp.errors import BodyError, MicroActionError, did_you_mean
from mhbp.ids import IdCounter
from recorders.events import Event, JointStates, MicroActionExecuted, MicroCall, PerceptionRecorded

PD_HZ = 4.0
"""Natural frequency of the PD loop for torque motors, in Hz."""

log = logging.getLogger("mhbp.body")


def _make_pd_servo(model: mujoco.MjModel, a: int, dof: int) -> tuple[float, float]:
    """Turn torque actuator ``a`` into a PD servo on its joint; returns ``(kp, kd)`` in N·m/rad, N·m·s/rad."""
    w = 2.0 * math.pi * PD_HZ
    m0 = float(model.dof_M0[dof])
    kp, kd = m0 * w * w, 2.0 * m0 * w
    gear = float(model.actuator_gear[a, 0])
    if model.actuator_ctrllimited[a]:  # the motor's strongest force: |gain| * max |ctrl|
        limit = abs(float(model.actuator_gainprm[a, 0])) * float(np.max(np.abs(model.actuator_ctrlrange[a])))
        lo, hi = -limit, limit
        if model.actuator_forcelimited[a]:
            lo, hi = max(lo, float(model.actuator_forcerange[a, 0])), min(hi, float(model.actuator_forcerange[a, 1]))
        model.actuator_forcelimited[a] = 1
        model.actuator_forcerange[a] = (lo, hi)
    model.actuator_ctrllimited[a] = 0
    model.actuator_gaintype[a] = mujoco.mjtGain.mjGAIN_FIXED
    model.actuator_gainprm[a, :] = 0.0
    model.actuator_gainprm[a, 0] = kp / gear
    model.actuator_biastype[a] = mujoco.mjtBias.mjBIAS_AFFINE
    model.actuator_biasprm[a, :] = 0.0
    # the bias acts on the actuator's length and velocity, which are gear * q and gear * qdot
    model.actuator_biasprm[a, 1:3] = (-kp / gear**2, -kd / gear**2)
    return kp, kd


class Controller:
    """Drives one body: motors by name, micro-actions, perception, pain, simulation time."""

    def __init__(self, body: Body, config: RunConfig) -> None:
        self.body, self.config = body, config
        model, data = body.model, body.data
        dt = float(config.run.timestep)
        if not (math.isfinite(dt) and 0.0 < dt <= 0.05):
            raise BodyError(f"run.timestep {dt!r} is not a usable MuJoCo step", hint="use e.g. 0.002 seconds")
        model.opt.timestep = dt
        self._dt = dt
        self._dt_ns = round(dt * 1e9)
        self._micro_steps = self._steps_for(config.run.micro_action_seconds, "run.micro_action_seconds")
        self._steps = 0
        self.motors: list[str] = [j.name for j in body.joints]
        self.ranges: dict[str, tuple[float, float]] = {j.name: j.range for j in body.joints}
        self.defaults: dict[str, float] = {j.name: j.default for j in body.joints}
        self.sensors: list[str] = list(body.sensors)
        self._joint = {j.name: j for j in body.joints}
        self._memory = dict(self.defaults)
        self._renderer: Any = None
        self.step_observers: list[Callable[[Controller], None]] = []
        """Called after every physics step with this controller (read-only use: time, ``body.data``)."""

        key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "default")
        if key >= 0:
            mujoco.mj_resetDataKeyframe(model, data, key)
        else:
            mujoco.mj_resetData(model, data)
        self.pd_gains: dict[str, tuple[float, float]] = {}
        for j in body.joints:
            if j.drive == "pd":
                self.pd_gains[j.name] = _make_pd_servo(model, j.actuator_id, j.dofadr)
        for j in body.joints:
            self._set_target(j.name, j.default)
        mujoco.mj_forward(model, data)
        self._key = key

    # ------------------------------------------------------------------ reading the body

    @property
    def time_ns(self) -> int:
        """Simulation time now, in integer nanoseconds (whole steps × step)."""
        return self._steps * self._dt_ns

    def remembered(self, motor: str) -> float:
        """The position the controller remembers for ``motor`` (what function_0005 perceives)."""
        return self._memory[self._motor(motor, "remembered()").name]

    def measured(self, motor: str) -> float:
        """The joint's actual position in the simulation."""
        return float(self.body.data.qpos[self._motor(motor, "measured()").qposadr])

    def joint_states(self) -> JointStates:
        """Measured positions of every motor, for viewing."""
        qpos = self.body.data.qpos
        return JointStates(t_ns=self.time_ns, positions={m: float(qpos[self._joint[m].qposadr]) for m in self.motors})

    def site_position(self, name: str) -> np.ndarray:
        """World position (x, y, z) of a site now (``right_hand``, ``left_hand``, ``head`` on atlas)."""
        model, data = self.body.model, self.body.data
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
        if sid < 0:
            raise BodyError(f"body '{self.body.name}' has no site '{name}'{did_you_mean(name, self.body.sites)}")
        mujoco.mj_kinematics(model, data)
        return np.array(data.site_xpos[sid])

    # ------------------------------------------------------------------ acting

    def validate(self, calls: Sequence[MicroCall]) -> None:
        """Check a whole macro-action; :class:`MicroActionError` before anything moves."""
        for index, call in enumerate(calls):
            self._check(call, index)

    def execute(self, action_id: int, index: int, call: MicroCall,
                rng: np.random.Generator, ids: IdCounter) -> list[Event]:
        """Run one call: its effect, then ``run.micro_action_seconds`` of simulation.

        A disabled call does nothing, takes no time and returns no events.
        """
        spec = self._check(call, index)
        if not call.enabled:
            return []
        params = resolve(spec, call.params, rng, self.config, f"call {index}: ")
        t = self.time_ns
        events: list[Event] = []
        extra_steps = 0

        def executed(**fields: Any) -> MicroActionExecuted:
            return MicroActionExecuted(t_ns=t, action_id=action_id, index=index, function=spec.name,
                                       params=params, direction=spec.direction, **fields)

        def perceive(name: str, value: float, source: str) -> PerceptionRecorded:
            return PerceptionRecorded(t_ns=t, perception_id=ids.next(), name=name, value=value,
                                      action_id=action_id, source=source)

        fn = spec.name
        if fn == "function_0001":
            log.info("function_0001: %s", params["text"])
            events.append(executed())
        elif fn == "function_0002":
            events.append(self._move(executed, params["motor"], params["position"] * params["multiplier"], True))
        elif fn == "function_0003":
            info = self.body.sensors[params["sensor"]]
            readings = perception.read(self.body, info, self._camera_picture)
            events.append(executed())
            events.extend(perceive(n, v, "sensor") for n, v in readings)
        elif fn == "function_0004":
            extra_steps = self._steps_for(params["seconds"], "function_0004 seconds")
            events.append(executed())
        elif fn == "function_0005":
            motor = params["motor"]
            events.append(executed(joint=motor))
            events.append(perceive(motor, self._memory[motor], "motor"))
        elif fn == "function_0006":
            for motor in self.motors:
                self._set_target(motor, self.defaults[motor])
                self._memory[motor] = self.defaults[motor]
            events.append(executed())
        elif fn == "function_0007":
            motor = params["motor"]
            keep = self.config.micro_actions.f0007_keeps_position
            events.append(self._move(executed, motor, self._memory[motor] + params["delta"], keep))
            if self.config.micro_actions.f0007_perceives:
                events.append(perceive(motor, self._memory[motor], "motor"))
        else:  # a registered spec without an implementation is a programming error
            raise NotImplementedError(fn)
        self._run(self._micro_steps + extra_steps)
        return events

    def set_pose(self, positions: dict[str, float]) -> None:
        """Put motors at ``positions`` now (an environment's reset, ``mhbp.tasks``): joint position,
        zero joint velocity, the motor's target and the remembered position; no time passes.
        A position outside a motor's range is refused (:class:`BodyError`)."""
        data = self.body.data
        for name, value in positions.items():
            self._motor(name, "set_pose()")
            lo, hi = self.ranges[name]
            if not (math.isfinite(value) and lo <= value <= hi):
                raise BodyError(f"set_pose(): {name} = {value!r} is outside the motor's range [{lo}, {hi}]")
        for name, value in positions.items():
            joint = self._joint[name]
            data.qpos[joint.qposadr] = float(value)
            data.qvel[joint.dofadr] = 0.0
            self._set_target(name, float(value))
            self._memory[name] = float(value)
        mujoco.mj_forward(self.body.model, data)

    def reset_body(self, positions: dict[str, float]) -> None:
        """An episode's start (``mhbp.tasks``): the whole body as it was built — every joint, the free
        root included, at its start position with zero velocity, every motor's target and remembered
        position at its default — then ``positions`` as :meth:`set_pose` puts them; no time passes."""
        for name, value in positions.items():
            self._motor(name, "reset_body()")
            lo, hi = self.ranges[name]
            if not (math.isfinite(value) and lo <= value <= hi):
                raise BodyError(f"reset_body(): {name} = {value!r} is outside the motor's range [{lo}, {hi}]")
        model, data = self.body.model, self.body.data
        time = data.time
        if self._key >= 0:
            mujoco.mj_resetDataKeyframe(model, data, self._key)
        else:
            mujoco.mj_resetData(model, data)
        data.time = time
        for name, value in self.defaults.items():
            self._set_target(name, value)
            self._memory[name] = value
        self.set_pose(positions)

    def advance(self, seconds: float) -> None:
        """Step the simulation for ``seconds`` (rounded to whole steps) with no action."""
        self._run(self._steps_for(seconds, "advance() seconds"))

    def close(self) -> None:
        """Free the camera renderer, if a camera was read."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ internals

    def _check(self, call: MicroCall, index: int) -> MicroActionSpec:
        where = f"call {index}: "
        if not isinstance(call, MicroCall):
            raise MicroActionError(f"{where}expected a MicroCall, got {type(call).__name__}")
        if not isinstance(call.function, str):
            raise MicroActionError(f"{where}function must be a string, got {call.function!r}")
        spec = spec_of(call.function, where)
        if not isinstance(call.enabled, bool):
            raise MicroActionError(f"{where}enabled must be true or false, got {call.enabled!r}")
        if spec.name not in self.config.micro_actions.enabled:
            raise MicroActionError(
                f"{where}{spec.name} is not enabled in this run",
                hint=f"micro_actions.enabled = {list(self.config.micro_actions.enabled)}",
            )
        check_params(spec, call.params, where)
        allowed = self.config.micro_actions.out_motors if spec.direction == "out" else self.config.micro_actions.in_motors
        for p in spec.params:
            value = call.params.get(p.name)
            if p.role == "motor" and value is not None:
                self._motor(value, f"{where}{spec.name}.motor")
                if allowed and value not in allowed:
                    field = "out_motors" if spec.direction == "out" else "in_motors"
                    raise MicroActionError(
                        f"{where}{spec.name} may not use motor '{value}' in this run",
                        hint=f"micro_actions.{field} = {list(allowed)}",
                    )
            if p.role == "sensor" and value is not None and value not in self.body.sensors:
                raise MicroActionError(
                    f"{where}{spec.name}.sensor: body '{self.body.name}' has no sensor '{value}'"
                    f"{did_you_mean(value, self.sensors)}; sensors: {', '.join(self.sensors) or 'none'}"
                )
        return spec

    def _motor(self, name: str, where: str) -> JointInfo:
        try:
            return self._joint[name]
        except KeyError:
            raise MicroActionError(
                f"{where}: body '{self.body.name}' has no motor '{name}'{did_you_mean(name, self.motors)}"
            ) from None

    def _move(self, executed: Any, motor: str, commanded: float, remember: bool) -> MicroActionExecuted:
        if not math.isfinite(commanded):
            raise MicroActionError(f"{motor}: commanded position {commanded!r} is not finite")
        lo, hi = self.ranges[motor]
        applied = min(max(commanded, lo), hi)
        self._set_target(motor, applied)
        if remember:
            self._memory[motor] = applied
        return executed(joint=motor, commanded=float(commanded), applied=float(applied),
                        pain=bool(commanded < lo or commanded > hi))

    def _set_target(self, motor: str, position: float) -> None:
        self.body.data.ctrl[self._joint[motor].actuator_id] = position

    def _steps_for(self, seconds: float, what: str) -> int:
        if isinstance(seconds, bool) or not isinstance(seconds, (int, float)) or not math.isfinite(seconds) or seconds < 0:
            raise BodyError(f"{what} must be a finite number of seconds >= 0, got {seconds!r}")
        return round(seconds / self._dt)

    def _run(self, steps: int) -> None:
        model, data = self.body.model, self.body.data
        if steps <= 0:
            return
        if not self.step_observers:
            mujoco.mj_step(model, data, steps)
            self._steps += steps
        else:  # one step at a time, the same integration as one mj_step(..., steps) call
            for _ in range(steps):
                mujoco.mj_step(model, data)
                self._steps += 1
                for observer in self.step_observers:
                    observer(self)
        if not np.all(np.isfinite(data.qpos)):
            raise BodyError(f"the simulation of body '{self.body.name}' diverged at t={self.time_ns} ns",
                            hint="lower run.timestep or the actuator gains in the MJCF")

    def _camera_picture(self, camera: str) -> np.ndarray:
        from mhbp.body.render import OffscreenRenderer  # deferred: an OpenGL context only for a camera reading

        if self._renderer is None:
            h, w = perception.CAMERA_SIZE
            self._renderer = OffscreenRenderer(self.body.model, w, h)
        mujoco.mj_forward(self.body.model, self.body.data)
        return self._renderer.render(self.body.data, camera)
