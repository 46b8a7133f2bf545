"""Simulation speed: real-time factor of the body with the controller running micro-actions.

For each body, the same simulated time is run twice in this process, side by side:

* ``controller`` — a Controller executing seeded random micro-actions (absolute and relative
  moves of random motors, motor perceptions, non-camera sensor reads), each taking
  ``run.micro_action_seconds``;
* ``plain`` — bare ``mujoco.mj_step`` on a fresh copy of the same model, replaying the controls
  the controller left in ``data.ctrl`` for each micro-action's slice (``mj_step(m, d, n)``) on the
  model as the controller set it up (torque motors turned into PD servos). This is the very same
  trajectory (checked: ``same`` column), so the ratio is the controller's own overhead.

It prints simulated seconds per wall second (real-time factor) for both and their ratio, and
the wall cost of one camera reading (render + grid summary). Wall time is measured here only.

    .venv/bin/python bench/sim_speed.py [--seconds 20] [--seed 1] [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "osmesa")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from mhbp.body import Controller, load_body  # noqa: E402
from mhbp.config.model import RunConfig  # noqa: E402
from mhbp.ids import IdCounter  # noqa: E402
from recorders.events import MicroCall  # noqa: E402


def random_call(controller: Controller, rng: np.random.Generator) -> MicroCall:
    motor = controller.motors[int(rng.integers(len(controller.motors)))]
    kind = int(rng.integers(4))
    if kind == 0:
        return MicroCall("function_0002", {"motor": motor, "position": {"random": "uniform", "low": -1.0, "high": 1.0}})
    if kind == 1:
        return MicroCall("function_0007", {"motor": motor, "delta": {"random": "uniform", "low": -0.5, "high": 0.5}})
    if kind == 2:
        return MicroCall("function_0005", {"motor": motor})
    sensors = [s for s, info in controller.body.sensors.items() if info.kind != "camera"]
    if sensors:
        return MicroCall("function_0003", {"sensor": sensors[int(rng.integers(len(sensors)))]})
    return MicroCall("function_0005", {"motor": motor})


def run_controller(body_name: str, seconds: float, seed: int) -> tuple[float, list, bytes]:
    """Wall seconds, the (steps, ctrl) of every slice, and the final qpos bytes."""
    config = RunConfig()
    controller = Controller(load_body(body_name), config)
    rng, ids = np.random.default_rng(seed), IdCounter()
    dt_ns = round(config.run.timestep * 1e9)
    end_ns = round(seconds * 1e9)
    slices, calls = [], 0
    wall = 0.0
    while controller.time_ns < end_ns:
        call = random_call(controller, rng)
        before = controller.time_ns
        start = time.perf_counter()
        controller.execute(calls, 0, call, rng, ids)
        wall += time.perf_counter() - start
        slices.append(((controller.time_ns - before) // dt_ns, controller.body.data.ctrl.copy()))
        calls += 1
    return wall, slices, controller.body.data.qpos.tobytes()


def run_plain(body_name: str, slices: list) -> tuple[float, bytes]:
    # the model as the controller set it up (timestep; torque motors turned into PD servos)
    model = Controller(load_body(body_name), RunConfig()).body.model
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "default")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    start = time.perf_counter()
    for steps, ctrl in slices:
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data, int(steps))
    return time.perf_counter() - start, data.qpos.tobytes()


def camera_cost(body_name: str, reads: int) -> float | None:
    controller = Controller(load_body(body_name), RunConfig())
    cameras = controller.body.cameras
    if not cameras:
        return None
    rng, ids = np.random.default_rng(0), IdCounter()
    call = MicroCall("function_0003", {"sensor": cameras[0]})
    controller.execute(0, 0, call, rng, ids)  # first read creates the GL context
    # subtract the simulation slice each call also takes, measured on function_0001
    start = time.perf_counter()
    for i in range(reads):
        controller.execute(i, 0, call, rng, ids)
    with_camera = time.perf_counter() - start
    start = time.perf_counter()
    for i in range(reads):
        controller.execute(i, 0, MicroCall("function_0001", {"text": ""}), rng, ids)
    without = time.perf_counter() - start
    controller.close()
    return (with_camera - without) / reads


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per measurement")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeat", type=int, default=5, help="measurements per body; the best is kept")
    parser.add_argument("--camera-reads", type=int, default=50)
    args = parser.parse_args()
    import gymnasium

    humanoid = str(Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets" / "humanoid.xml")
    print(f"mujoco {mujoco.__version__}, timestep {RunConfig().run.timestep} s, "
          f"micro-action {RunConfig().run.micro_action_seconds} s, {args.seconds:g} s simulated, best of {args.repeat}")
    print(f"{'body':<22}{'calls':>7}{'controller RTF':>16}{'plain RTF':>12}{'ratio':>8}{'same':>6}")
    for name, label in (("atlas", "atlas (position)"), (humanoid, "gym humanoid (PD)")):
        best_c, best_p, slices, same = float("inf"), float("inf"), [], False
        for r in range(args.repeat):
            if r % 2 == 0 or not slices:  # alternate which one runs first
                wall_c, slices, final_c = run_controller(name, args.seconds, args.seed)
                wall_p, final_p = run_plain(name, slices)
            else:
                wall_p, final_p = run_plain(name, slices)
                wall_c, slices, final_c = run_controller(name, args.seconds, args.seed)
            best_c, best_p, same = min(best_c, wall_c), min(best_p, wall_p), final_c == final_p
        sim = sum(n for n, _ in slices) * RunConfig().run.timestep
        rtf_c, rtf_p = sim / best_c, sim / best_p
        print(f"{label:<22}{len(slices):>7}{rtf_c:>16.1f}{rtf_p:>12.1f}{rtf_c / rtf_p:>8.2f}{'yes' if same else 'no':>6}")
    cost = camera_cost("atlas", args.camera_reads)
    if cost is not None:
        print(f"atlas camera reading (64x48 render + 3x3 grid): {cost * 1e3:.1f} ms wall each")


if __name__ == "__main__":
    main()
