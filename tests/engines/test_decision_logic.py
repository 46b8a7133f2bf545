"""Pure logic of the Decision Engine: current state, clustering, ranking, valuation, choice."""

from __future__ import annotations

import pytest

from mhbp.engines import paths as _paths
from mhbp.engines import similarity as _similarity
from mhbp.engines.similarity import Cluster, Reading
from mhbp.actions.macro import parse_calls_json
from mhbp.errors import GraphError
from recorders.events import CandidatePath


def test_current_state_takes_newest_reading_per_name():
    rows = [{"id": 9, "name": "A", "value": 2.0}, {"id": 8, "name": "B", "value": 1.0}, {"id": 7, "name": "A", "value": 0.1}]
    ids, values = _similarity.current_state(rows)
    assert ids == (9, 8, 7) and values == {"A": 2.0, "B": 1.0}
    assert _similarity.newest_ids(rows) == (9, 8)


def test_search_ranges_contain_the_exact_threshold():
    (row,) = _similarity.search_ranges({"A": 0.3}, 0.1)
    assert row["lo"] <= 0.2 and row["hi"] >= 0.4 and row["lo"] > 0.19


def test_clusters_split_on_the_window_from_the_first_reading():
    rs = [Reading(1, "A", 0), Reading(2, "B", 900), Reading(3, "A", 1_100), Reading(4, "C", 2_050)]
    got = _similarity.clusters(rs, 1_000)
    assert [[r.id for r in c.readings] for c in got] == [[1, 2], [3, 4]]


def test_rank_clusters_by_size_then_names_then_newest():
    small = Cluster((Reading(1, "A", 0),))
    big_old = Cluster((Reading(2, "A", 10), Reading(3, "A", 11)))
    big_new = Cluster((Reading(4, "A", 50), Reading(5, "A", 51)))
    wide = Cluster((Reading(6, "A", 90), Reading(7, "B", 91)))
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
    row = {"node_ids": [1, 2, 3, 4], "action_lists": [[], [11], []], "end_t": 30, "end_action": None}
    nxt = _paths.NextState(40, (12, 13))
    steps = _paths.plan_steps(row, nxt, {12: 25, 13: 35})
    assert steps == [(11, 3), (12, 40)]  # 13 was created after the reward
    assert _paths.plan_steps(row | {"end_action": 14}, None, {}) == [(11, 3), (14, None)]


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
        readings = [_similarity.Reading(i, nm, t) for i, nm, t in zip(ids, names, ts)]
        want = [(c.last.t_ns, c.last.id) for c in _similarity.rank_clusters(_similarity.clusters(readings, window), min_names)]
        assert _similarity.ranked_points(ids, names, ts, window, min_names) == want
