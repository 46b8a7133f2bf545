"""Pure logic of the Decision Engine: current state, clustering, ranking, valuation, choice."""

from __future__ import annotations

import pytest

from mhbp.engines import paths as _paths
from mhbp.engines import similarity as _similarity
from mhbp.engines.memory import NextState, Path, Reading
from mhbp.engines.similarity import Cluster
from mhbp.actions.macro import parse_calls_json
from mhbp.errors import GraphError
from recorders.events import CandidatePath


def reading(rid: int, name: str, t_ns: int, value: float = 0.0) -> Reading:
    return Reading(id=rid, name=name, value=value, t_ns=t_ns)


def test_current_state_takes_newest_reading_per_name():
    rows = [Reading(9, "A", 2.0, 30), Reading(8, "B", 1.0, 20), Reading(7, "A", 0.1, 10)]
    ids, values = _similarity.current_state(rows)
    assert ids == (9, 8, 7) and values == {"A": 2.0, "B": 1.0}
    assert _similarity.newest_ids(rows) == (9, 8)


def test_search_ranges_contain_the_exact_threshold():
    (row,) = _similarity.search_ranges({"A": 0.3}, 0.1)
    assert row.name == "A" and row.value == 0.3
    assert row.lo <= 0.2 and row.hi >= 0.4 and row.lo > 0.19


def test_clusters_split_on_the_window_from_the_first_reading():
    rs = [reading(1, "A", 0), reading(2, "B", 900), reading(3, "A", 1_100), reading(4, "C", 2_050)]
    got = _similarity.clusters(rs, 1_000)
    assert [[r.id for r in c.readings] for c in got] == [[1, 2], [3, 4]]


def test_rank_clusters_by_size_then_names_then_newest():
    small = Cluster((reading(1, "A", 0),))
    big_old = Cluster((reading(2, "A", 10), reading(3, "A", 11)))
    big_new = Cluster((reading(4, "A", 50), reading(5, "A", 51)))
    wide = Cluster((reading(6, "A", 90), reading(7, "B", 91)))
    assert _similarity.rank_clusters([small, big_old, big_new, wide], 0) == [wide, big_new, big_old, small]
    assert _similarity.rank_clusters([small, big_old, wide], 2) == [wide]


def test_pick_states_dedups_and_bounds():
    assert _similarity.pick_states([5, None, 5, 9, 3, 4], exclude=9, limit=2) == [5, 3]


def test_differs_too_much_only_on_shared_names():
    assert not _similarity.differs_too_much({"A": 1.0, "Z": 9.0}, {"A": 1.4}, 0.5)
    assert _similarity.differs_too_much({"A": 1.0}, {"A": 1.6}, 0.5)


def test_path_value_and_choice():
    assert _paths.path_value([5.0, -3.0], 3, 0.5) == 5.0 - 3.0 - 1.5
    mk = lambda v, acts=(1,): CandidatePath(1, (1, 2), (v,), 1, v, acts)  # noqa: E731
    assert _paths.choose([mk(3.0), mk(2.0)], -1.0) == 0
    assert _paths.choose([mk(3.0, ()), mk(2.0)], -1.0) == 1  # a path that replays nothing is skipped
    assert _paths.choose([mk(-1.0), mk(-2.0)], -1.0) is None  # not above the cost of doing nothing
    assert _paths.choose([], -1.0) is None


def test_plan_steps_add_the_closing_action_that_earned_the_reward():
    def path(next_state: NextState | None, end_action: int | None = None) -> Path:
        return Path(start=1, rank=0, steps=3, value=5.0, rewards=(5.0,), node_ids=(1, 2, 3, 4),
                    action_lists=((), (11,), ()), end_t=30, end_action=end_action, next_state=next_state)

    assert _paths.plan_steps(path(NextState(40, (12, 13), (25, 35)))) == [(11, 3), (12, 40)]  # 13 came after the reward
    assert _paths.plan_steps(path(NextState(40, (12, 99), (25, None)))) == [(11, 3), (12, 40)]  # 99 is not in memory
    assert _paths.plan_steps(path(NextState(40, (11, 12), (5, 30)))) == [(11, 3), (12, 40)]  # 11 is replayed once
    assert _paths.plan_steps(path(None, end_action=14)) == [(11, 3), (14, None)]
    candidate = _paths.candidate(path(None, end_action=14), [(11, 3), (14, None)], 0.5)
    assert candidate == CandidatePath(1, (1, 2, 3, 4), (5.0,), 3, 5.0 - 1.5, (11, 14))


def test_parse_calls_refuses_malformed_json():
    def parse_calls(text, action_id):  # as the Decision Engine and Brainstorm read an Action node
        return parse_calls_json(text, f"Action {action_id}: 'calls'", error=GraphError, strict=False)

    assert parse_calls('[{"function": "function_0004", "params": {}, "enabled": true}]', 3)[0].function == "function_0004"
    with pytest.raises(GraphError, match="Action 3"):
        parse_calls("[{]", 3)
    with pytest.raises(GraphError, match="Action 3: 'calls', call 0: missing 'function'"):
        parse_calls('[{"params": {}}]', 3)
    with pytest.raises(GraphError, match="call 0: 'params' must be an object"):
        parse_calls('[{"function": "function_0004", "params": [1]}]', 3)
    # the shape only: the spec was checked when the action was made, and is again when it runs
    assert parse_calls('[{"function": "function_0002", "params": {"name": "RArmEly"}}]', 3)[0].params == {"name": "RArmEly"}


def test_ranked_points_equal_the_cluster_ranking_on_random_readings():
    import numpy as np

    rng = np.random.default_rng(11)
    for _ in range(300):
        n = int(rng.integers(0, 60))
        times = sorted(int(t) for t in rng.integers(0, 20, size=n))
        rows = sorted(((t, k + 1, str(rng.choice(list("abc")))) for k, t in enumerate(times)), reverse=True)
        ids, names, ts = [r[1] for r in rows], [r[2] for r in rows], [r[0] for r in rows]
        window, min_names = int(rng.integers(0, 5)), int(rng.integers(0, 4))
        readings = [reading(i, nm, t) for i, nm, t in zip(ids, names, ts)]
        want = [(c.last.t_ns, c.last.id) for c in _similarity.rank_clusters(_similarity.clusters(readings, window), min_names)]
        assert _similarity.ranked_points(ids, names, ts, window, min_names) == want
