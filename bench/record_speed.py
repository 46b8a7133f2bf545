"""Record throughput: simulated seconds per wall second with all engines running, and ÷ bare physics.

Records each experiment for ``--sim-seconds`` (default 60) with the scripted tutor, against the
Neo4j named by ``NEO4J_*`` (or the local one), in each variant:

* ``defaults``: what ``mhbp record`` does by default (all engines, ``--graph live``);
* ``graph none``: ``--graph none`` (no live graph; refused while the Decision Engine reads Neo4j);
* ``memory neo4j``: ``[decision] memory = "neo4j"`` (when this mHBP's config has the setting).

Every ``mujoco.mj_step`` call of the ``defaults`` run is noted (its ``data.ctrl`` and step count,
a copy of a few dozen floats per call); afterwards the same controls are replayed with bare
``mj_step`` on a fresh copy of the model as the controller set it up (same trajectory), so
``ratio_to_bare_physics`` = recording RTF ÷ bare-physics RTF is measured in one process, side by
side (target ≥ 0.8). It also prints, per run, the share of wall time the recording waited for the
graph, this process's CPU time, events and decision cycles.

    .venv/bin/python bench/record_speed.py [--sim-seconds 60] [--seed 1] [--json] [EXPERIMENT ...]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import tempfile
import time
from pathlib import Path
from typing import Any


class _StepLog:
    """Notes every ``mujoco.mj_step`` call (controls and step count) while installed."""

    def __init__(self) -> None:
        self.calls: list[tuple[Any, int]] = []
        self._original: Any = None

    def __enter__(self) -> _StepLog:
        import mujoco

        self._original = original = mujoco.mj_step
        calls = self.calls

        def noted(model: Any, data: Any, nstep: int = 1) -> None:
            calls.append((data.ctrl.copy(), nstep))
            original(model, data, nstep)

        mujoco.mj_step = noted
        return self

    def __exit__(self, *exc: object) -> None:
        import mujoco

        mujoco.mj_step = self._original


def _bare_physics(config: Any, calls: list[tuple[Any, int]]) -> tuple[float, float]:
    """(wall seconds, simulated seconds) of bare mj_step over ``calls`` on a fresh model."""
    import mujoco

    from mhbp.body import load_body
    from mhbp.body.controller import Controller

    controller = Controller(load_body(config.body.path), config)
    model = controller.body.model
    data = mujoco.MjData(model)
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "default")
    if key >= 0:
        mujoco.mj_resetDataKeyframe(model, data, key)
    mujoco.mj_forward(model, data)
    start = time.perf_counter()
    for ctrl, steps in calls:
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data, steps)
    wall = time.perf_counter() - start
    return wall, sum(n for _, n in calls) * model.opt.timestep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiments", nargs="*", default=["experiment-11"])
    parser.add_argument("--sim-seconds", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    from mhbp.errors import MhbpError
    from mhbp.graphdb.connect import open_driver, resolve_settings
    from mhbp.run.record import record, resolve_config
    from projections.fingerprint import graph_drop

    from mhbp.config.model import RunConfig

    has_memory = hasattr(RunConfig().decision, "memory")
    variants: list[tuple[str, dict[str, Any]]] = [("defaults", {}), ("graph none", {"graph": "none"})]
    if has_memory:
        variants.append(("memory neo4j", {"decision_memory": "neo4j"}))
    settings = resolve_settings()
    driver = open_driver(settings)
    out: dict[str, Any] = {"sim_seconds": args.sim_seconds, "seed": args.seed, "experiments": {}}
    print(f"{'experiment':<15}{'variant':<14}{'sim s':>7}{'wall s':>8}{'RTF':>7}{'graph wait %':>13}{'CPU s':>7}"
          f"{'events':>8}{'cycles':>8}{'÷ bare':>8}")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for name in args.experiments:
                config = resolve_config(name, sim_seconds=args.sim_seconds, tutor="scripted")
                rows: dict[str, Any] = {}
                bare_rtf = None
                for label, extra in variants:
                    path = Path(tmp) / f"{name}-{label.replace(' ', '-')}.mcap"
                    log = _StepLog()
                    t0, c0 = time.perf_counter(), time.process_time()
                    try:
                        if label == "defaults":
                            with log:
                                result = record(config, args.seed, out=path, driver=driver, database=settings.database)
                        else:
                            run_config = config
                            if "decision_memory" in extra:
                                run_config = dataclasses.replace(
                                    config, decision=dataclasses.replace(config.decision, memory=extra.pop("decision_memory")))
                            result = record(run_config, args.seed, out=path, driver=driver, database=settings.database, **extra)
                    except MhbpError as exc:
                        rows[label] = {"refused": exc.message}
                        print(f"{name:<15}{label:<14} refused: {exc.message}")
                        continue
                    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                    s = result.stats
                    rtf = s.sim_ns / 1e9 / wall
                    if label == "defaults":
                        bare_wall, bare_sim = _bare_physics(config, log.calls)
                        bare_rtf = bare_sim / bare_wall
                    ratio = rtf / bare_rtf if bare_rtf else float("nan")
                    rows[label] = {
                        "wall_s": round(wall, 2), "rtf": round(rtf, 3), "graph_wait_share": round(result.flush_seconds / wall, 3),
                        "cpu_s": round(cpu, 2), "events": s.events, "cycles": s.cycles, "ratio_to_bare_physics": round(ratio, 4),
                    }
                    print(f"{name:<15}{label:<14}{s.sim_ns / 1e9:>7.1f}{wall:>8.2f}{rtf:>7.2f}"
                          f"{100 * result.flush_seconds / wall:>12.1f}%{cpu:>7.2f}{s.events:>8}{s.cycles:>8}{ratio:>8.3f}")
                    graph_drop(driver, settings.database, result.header.run_id)
                rows["bare_physics_rtf"] = round(bare_rtf, 2) if bare_rtf else None
                print(f"{name:<15}{'bare mj_step':<14}{'':>7}{'':>8}{bare_rtf or float('nan'):>7.1f}  (same controls, same process)")
                out["experiments"][name] = rows
    finally:
        driver.close()
    first = out["experiments"][args.experiments[0]]
    out["ratio_to_bare_physics"] = first.get("defaults", {}).get("ratio_to_bare_physics")
    out["ratio_to_bare_physics_graph_none"] = first.get("graph none", {}).get("ratio_to_bare_physics")
    out["ratio_to_bare_physics_memory_neo4j"] = first.get("memory neo4j", {}).get("ratio_to_bare_physics") if has_memory else None
    if not has_memory:
        out["memory_neo4j"] = "this mHBP's config has no [decision] memory setting yet"
    if args.json:
        print(json.dumps(out, sort_keys=True))


if __name__ == "__main__":
    main()
