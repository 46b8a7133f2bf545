"""Experiment 11's exploration keeps babbling: with ``babbling.own_timer = false`` the Decision
Engine's exploration babbles instead of brainstorming when it is "time to Babble" (figs. 43/44:
"no actions to brainstorm or time to Babble. Lets do some babbling"), not only while memory holds
fewer than two macro-actions. Before, exploration in experiment 11 babbled exactly twice per run
and then only recombined those two babbles, so a seed whose first babbles moved the wrist never
moved another joint (seed 5: 0 tutor rewards in 600 simulated s).

Real MuJoCo, no graph (``graph="none"``; the run lease still needs the test Neo4j until the graph
is only a sink)."""

from __future__ import annotations

import dataclasses

from mhbp.config.model import RunConfig
from mhbp.run.record import record, resolve_config
from mhbp.run.timers import NS
from recorders.events import MacroActionCreated, MicroActionExecuted
from recorders.reader import read_events

SEED = 5
"""The seed of experiment 11 whose first two babbles both move RArmUwy (the wrist)."""


def _babbles(tmp_path, config: RunConfig, run_id: str, driver, database: str) -> tuple[list[MacroActionCreated], set[str]]:
    out = tmp_path / f"{run_id}.mcap"
    record(config, SEED, out=out, driver=driver, database=database, run_id=run_id, graph="none", handle_sigint=False)
    events, status = read_events(out)
    assert status.complete
    babbles = [e for e in events if isinstance(e, MacroActionCreated) and e.engine == "babbling" and e.direction == "out"]
    moved = {e.joint for e in events if isinstance(e, MicroActionExecuted) and e.direction == "out" and e.joint}
    return babbles, moved


def test_exploration_babbles_when_it_is_time_to_babble(tmp_path, neo4j_driver, neo4j_settings, run_id) -> None:
    config = resolve_config("experiment-11", sim_seconds=60.0, tutor="scripted")
    assert not config.babbling.own_timer and config.babbling.interval_seconds == 2.0
    babbles, moved = _babbles(tmp_path, config, run_id, neo4j_driver, neo4j_settings.database)
    assert len(babbles) >= 5, [b.t_ns / NS for b in babbles]
    gaps = [b.t_ns - a.t_ns for a, b in zip(babbles, babbles[1:])]
    # the first two come while memory holds fewer than two macro-actions ("no actions to brainstorm")
    assert min(gaps[1:]) >= 2 * NS, "after those, at most one babble per interval_seconds"
    assert len(moved) >= 3, moved

    # the reading before: no own timer (interval 0) and so never "time to Babble"
    before = dataclasses.replace(config, babbling=dataclasses.replace(config.babbling, interval_seconds=0.0, own_timer=True))
    old, old_moved = _babbles(tmp_path, before, run_id + "-before", neo4j_driver, neo4j_settings.database)
    assert len(old) == 2 and old_moved == {"RArmUwy"}, (len(old), old_moved)


def test_own_timer_is_in_the_header_only_when_it_is_off() -> None:
    ten, eleven = resolve_config("experiment-10").to_dict(), resolve_config("experiment-11").to_dict()
    assert "own_timer" not in ten["babbling"], "a run without it keeps its header and run id"
    assert eleven["babbling"]["own_timer"] is False
    from mhbp.config.schema import config_from_dict

    assert config_from_dict(ten).babbling.own_timer is True and config_from_dict(eleven).babbling.own_timer is False
