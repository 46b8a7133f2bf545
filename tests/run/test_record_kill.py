"""kill -9 of a recording at many seeded instants: the live graph never holds an event the log
has not written, and projecting the (recovered) log makes the graph a fresh projection of it
(issue 16 item 3). The child reports its progress; the parent kills it once a seeded number of
events is reached, so the kills land at different points of the log/graph pipeline."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from mhbp.run.options import partial_path
from projections.project import project_events_as
from projections.fingerprint import graph_drop, graph_fingerprint
from projections.graph import GraphProjector
from projections.project import project_log
from recorders.reader import open_log
from recorders.recovery import recover

pytestmark = pytest.mark.mujoco  # the children record (MuJoCo)
ROOT = Path(__file__).resolve().parents[2]
CHILD = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    from mhbp.run.record import record, resolve_config

    experiment, out, run_id = sys.argv[1], Path(sys.argv[2]), sys.argv[3]
    seen = [0]

    def on_step(stats):
        if stats.events >= seen[0] + 25:
            seen[0] = stats.events
            print(stats.events, flush=True)

    record(resolve_config(experiment, sim_seconds=600), 3, out=out, run_id=run_id, on_step=on_step)
    print("done", flush=True)
    """
)

KILLS = [("baseline", 1), ("experiment-11", 2), ("baseline", 3), ("experiment-11", 4), ("baseline", 5)]


@pytest.mark.parametrize(("experiment", "instant"), KILLS)
def test_kill_9_leaves_a_graph_behind_its_log_and_project_makes_it_the_log_s_projection(
    tmp_path, experiment, instant, cleanup, neo4j_driver, neo4j_settings, neo4j_env
) -> None:
    run_id = f"kill-{instant}-{os.getpid()}"
    fresh = f"{run_id}-fresh"
    cleanup.extend([run_id, fresh])
    target = int(np.random.default_rng(instant).integers(30, 400))  # seeded kill instant (events written)
    out = tmp_path / "k.mcap"
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    env = {**os.environ, **neo4j_env, "PYTHONPATH": str(ROOT)}
    errors = (tmp_path / "child.err").open("w")
    child = subprocess.Popen([sys.executable, str(script), experiment, str(out), run_id],
                             stdout=subprocess.PIPE, stderr=errors, text=True, cwd=ROOT, env=env)
    try:
        assert child.stdout is not None
        for line in child.stdout:
            if line.strip() == "done" or int(line) >= target:
                break
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
        errors.close()
    assert child.returncode == -signal.SIGKILL, (tmp_path / "child.err").read_text()
    log = partial_path(out)
    status = open_log(log).status()
    assert not status.complete and status.count > 1

    db = neo4j_settings.database
    graph = GraphProjector(neo4j_driver, db)
    held = graph.position(run_id)
    assert held is None or held < status.count, f"the graph holds event {held}, the log only {status.count - 1}"
    result = project_log(log, {"graph": graph})
    assert result.rebuilt == {}, result.rebuilt  # the live graph was a projection of a prefix of the log

    project_events_as(neo4j_driver, db, open_log(log).events(), fresh)
    expected = graph_fingerprint(neo4j_driver, db, fresh)
    assert graph_fingerprint(neo4j_driver, db, run_id) == expected

    fixed = tmp_path / "fixed.mcap"
    recover(log, fixed)
    again = project_log(fixed, {"graph": GraphProjector(neo4j_driver, db)})
    assert again.already_complete and again.rebuilt == {}
    assert graph_fingerprint(neo4j_driver, db, run_id) == expected
    graph_drop(neo4j_driver, db, fresh)
