"""The Decision Engine against a real Neo4j, on hand-built episodes (one fresh run per test)."""

from __future__ import annotations

import dataclasses

import pytest

from mhbp.config.model import RunConfig
from mhbp.errors import ConfigError
from recorders.events import DecisionMade, MacroActionCreated, StateCreated, encode
from tests.factories import decision_graph as g


def config(**decision) -> RunConfig:
    base = RunConfig()
    graph = decision.pop("graph", None)
    cfg = dataclasses.replace(base, decision=dataclasses.replace(base.decision, **decision))
    if graph is not None:
        cfg = dataclasses.replace(cfg, graph=dataclasses.replace(cfg.graph, sequence_rel=graph))
    return cfg


@pytest.fixture(scope="module")
def db(neo4j_driver, neo4j_settings):
    g.ensure_schema(neo4j_driver, neo4j_settings.database)
    return neo4j_driver, neo4j_settings.database


class Env:
    """One test's run: ``env(episode, cfg)`` writes it and returns an engine over it (reading the
    memory backend the test is parametrised with)."""

    def __init__(self, driver, database: str, run_id: str, memory: str) -> None:
        self.driver, self.database, self.run_id, self.memory = driver, database, run_id, memory
        self.written: RunConfig | None = None

    def __call__(self, episode: g.Episode, cfg: RunConfig):
        g.write(self.driver, self.database, self.run_id, cfg, episode)
        self.written = cfg
        return self.engine(cfg, episode)

    def engine(self, cfg: RunConfig, episode: g.Episode):
        """Another engine over the same graph (fresh id counter after the episode's ids)."""
        return g.engine(self.driver, self.database, self.run_id, cfg, episode, memory=self.memory, written=self.written)


@pytest.fixture(params=["inproc", "neo4j"])
def graph(db, run_id, request):
    """An :class:`Env` for each memory backend; the run is deleted afterwards."""
    env = Env(db[0], db[1], run_id, request.param)
    yield env
    g.delete(db[0], db[1], run_id)


def two_rewards(first: float = 5.0, second: float = -3.0) -> tuple[g.Episode, dict[str, int]]:
    """S1 (A=0.5, B=1.0) -a1-> R1 -> S2 -a2-> R2 -> S3, then the same readings again at t=10."""
    ep = g.Episode()
    ids = {}
    ep.perceive(1.0, "A", 0.5)
    ep.perceive(1.1, "B", 1.0)
    ids["s1"] = ep.state(1.5)
    ids["a1"] = ep.action(2.0, position=2.0)
    ep.perceive(2.2, "A", 2.0, action=ids["a1"])
    ids["r1"] = ep.reward(2.5, first, action=ids["a1"])
    ids["s2"] = ep.state(3.0, (ids["a1"],))
    ids["a2"] = ep.action(3.2, joint="B", position=3.0)
    ep.perceive(3.4, "B", 3.0, action=ids["a2"])
    ids["r2"] = ep.reward(3.6, second, action=ids["a2"])
    ids["s3"] = ep.state(4.0, (ids["a2"],))
    ep.perceive(10.0, "A", 0.5)
    ep.perceive(10.1, "B", 1.0)
    return ep, ids


def decision_of(result) -> DecisionMade:
    made = [e for e in result.events if isinstance(e, DecisionMade)]
    assert len(made) == 1
    return made[0]


def test_picks_the_highest_valued_path_and_plans_its_actions(graph):
    ep, ids = two_rewards(5.0, -3.0)
    engine = graph(ep, config())
    result = engine.cycle(g.ns(11.0), 7, ())
    state, made = result.events[0], result.events[1]
    assert isinstance(state, StateCreated) and state.values == {"A": 0.5, "B": 1.0}
    assert made.similar_states == (ids["s1"],)
    values = sorted((c.value for c in made.candidates), reverse=True)
    assert values == [5.0, 2.0]
    assert result.outcome == "decide" and made.chosen is not None
    best = made.candidates[made.chosen]
    assert best.value == max(c.value for c in made.candidates) == made.best_value
    assert best.node_ids == (ids["s1"], ids["r1"]) and best.action_ids == (ids["a1"],)
    copies = [e for e in result.events if isinstance(e, MacroActionCreated)]
    assert [c.parents for c in copies] == [(ids["a1"],)] and copies[0].engine == "decision"
    assert [s.action_id for s in result.plan] == [copies[0].action_id]
    assert result.plan[0].calls == copies[0].calls and result.plan[0].calls[0].params["position"] == 2.0
    # the State that followed a1 in the past: A had moved to 2.0
    assert result.plan[0].expected == {"A": 2.0, "B": 1.0}
    assert state.state_id < copies[0].action_id


def test_the_longer_path_wins_when_its_sum_is_higher(graph):
    ep, ids = two_rewards(1.0, 4.0)
    result = graph(ep, config()).cycle(g.ns(11.0), 1, ())
    made = decision_of(result)
    best = made.candidates[made.chosen]
    assert best.value == 5.0 and best.node_ids[-1] == ids["r2"]
    assert best.action_ids == (ids["a1"], ids["a2"])
    assert [s.expected["B"] for s in result.plan] == [1.0, 3.0]


@pytest.mark.parametrize(
    ("flags", "outcome"),
    [({}, "nothing"), ({"explore_when_undecided": True}, "brainstorm"),
     ({"perceive_when_undecided": True, "explore_when_undecided": True}, "perceive")],
)
def test_refuses_paths_below_the_cost_of_doing_nothing(graph, flags, outcome):
    ep, _ = two_rewards(-5.0, -3.0)
    result = graph(ep, config(**flags)).cycle(g.ns(11.0), 1, ())
    made = decision_of(result)
    assert made.candidates and all(c.value <= -1.0 for c in made.candidates)
    assert made.chosen is None and result.plan == [] and result.outcome == outcome == made.outcome
    assert "CANNOT DECIDE" in made.reason
    assert not any(isinstance(e, MacroActionCreated) for e in result.events)


def test_prose_reading_follows_a_penalty_above_the_cost_of_doing_nothing(graph):
    ep, ids = two_rewards(-0.5, -3.0)
    made = decision_of(graph(ep, config(threshold_reading="prose")).cycle(g.ns(11.0), 1, ()))
    assert made.outcome == "decide" and made.best_value == -0.5


@pytest.mark.parametrize(("first", "decides"), [(-0.5, False), (0.9, False), (1.5, True)])
def test_pseudocode_reading_needs_a_path_above_minus_the_cost(graph, first, decides):
    """Fig. 39: pathsMaxValue = -costOfDoingNothing, so with the cost at -1 a path must beat +1."""
    ep, ids = two_rewards(first, -3.0)
    made = decision_of(graph(ep, config()).cycle(g.ns(11.0), 1, ()))
    assert made.best_value == first and (made.outcome == "decide") is decides
    if not decides:
        assert "pathsMaxValue (1.0" in made.reason


def test_a_threshold_reading_that_does_not_exist_is_refused() -> None:
    from mhbp.engines.decision import check_config
    from mhbp.errors import ConfigError

    with pytest.raises(ConfigError, match="threshold_reading = 'maybe'"):
        check_config(config(threshold_reading="maybe"))


def test_babbles_when_there_is_nothing_to_brainstorm(graph):
    ep = g.Episode()
    ep.perceive(1.0, "A", 0.5)
    a1 = ep.action(1.2)
    ep.state(1.5, (a1,))
    ep.perceive(10.0, "A", 0.5)
    result = graph(ep, config(explore_when_undecided=True)).cycle(g.ns(11.0), 1, ())
    assert result.outcome == "babble"
    assert decision_of(result).reason.startswith("no path (policy) was found")


def test_cost_per_step_favours_short_paths(graph):
    ep = g.Episode()
    ep.perceive(1.0, "A", 0.5)
    s1 = ep.state(1.5)
    a1 = ep.action(2.0)
    r1 = ep.reward(2.5, 3.0)
    s2 = ep.state(3.0, (a1,))
    a2 = ep.action(3.5)
    s3 = ep.state(4.0, (a2,))
    s4 = ep.state(5.0)
    r2 = ep.reward(5.5, 1.0)
    ep.perceive(10.0, "A", 0.5)
    free = decision_of(graph(ep, config()).cycle(g.ns(11.0), 1, ()))
    costly = decision_of(graph.engine(config(cost_per_step=0.5), ep).cycle(g.ns(11.0), 1, ()))
    long_path = (s1, r1, s2, s3, s4, r2)
    assert free.candidates[free.chosen].node_ids == long_path and free.best_value == 4.0
    assert costly.candidates[costly.chosen].node_ids == (s1, r1)
    assert costly.best_value == 3.0 - 0.5
    assert {c.node_ids: c.value for c in costly.candidates}[long_path] == 4.0 - 5 * 0.5


@pytest.mark.parametrize(("hops", "ends"), [(1, {"r1"}), (2, {"r1"}), (3, {"r1", "r2"})])
def test_max_hops_bounds_the_paths(graph, hops, ends):
    ep, ids = two_rewards(5.0, -3.0)
    made = decision_of(graph(ep, config(max_hops=hops)).cycle(g.ns(11.0), 1, ()))
    assert {c.node_ids[-1] for c in made.candidates} == {ids[e] for e in ends}
    assert all(c.steps <= hops for c in made.candidates)


def test_no_path_when_the_reward_is_beyond_max_hops(graph):
    ep2 = g.Episode()
    ep2.perceive(1.0, "A", 0.5)
    ep2.state(1.5)
    ep2.state(2.0)
    ep2.state(2.5)
    ep2.reward(3.0, 10.0)
    ep2.perceive(10.0, "A", 0.5)
    made = decision_of(graph(ep2, config(max_hops=2)).cycle(g.ns(11.0), 1, ()))
    assert made.similar_states and made.candidates == () and made.outcome == "nothing"


@pytest.mark.parametrize(("threshold", "found"), [(0.01, False), (0.1, True)])
def test_similarity_threshold(graph, threshold, found):
    ep = g.Episode()
    ep.perceive(1.0, "A", 0.55)
    s1 = ep.state(1.5)
    ep.perceive(10.0, "A", 0.5)
    made = decision_of(graph(ep, config(similarity_threshold=threshold)).cycle(g.ns(11.0), 1, ()))
    assert made.similar_states == ((s1,) if found else ())


@pytest.mark.parametrize(("count", "expect"), [(0, ["s_one", "s_two"]), (1, ["s_one", "s_two"]), (2, ["s_two"]), (3, [])])
def test_max_perception_name_count_and_cluster_ranking(graph, count, expect):
    ep = g.Episode()
    ids = {}
    ep.perceive(1.0, "A", 0.5)        # cluster 1: one matching name
    ids["s_one"] = ep.state(1.5)
    ep.perceive(5.0, "A", 0.5)        # cluster 2: two matching names, three readings
    ep.perceive(5.1, "B", 1.0)
    ep.perceive(5.2, "A", 0.505)
    ids["s_two"] = ep.state(5.5)
    ep.perceive(9.0, "C", 7.0)
    ep.perceive(10.0, "A", 0.5)
    ep.perceive(10.1, "B", 1.0)
    made = decision_of(graph(ep, config(max_perception_name_count=count)).cycle(g.ns(11.0), 1, ()))
    # the most populated cluster comes first
    assert list(made.similar_states) == [ids[k] for k in sorted(expect, key=lambda k: k != "s_two")]


def test_cluster_window_splits_readings(graph):
    ep = g.Episode()
    ep.perceive(1.0, "A", 0.5)
    s1 = ep.state(1.2)
    ep.perceive(4.0, "B", 1.0)
    s2 = ep.state(4.2)
    ep.perceive(10.0, "A", 0.5)
    ep.perceive(10.1, "B", 1.0)
    wide = decision_of(graph(ep, config(cluster_window_seconds=5.0, max_perception_name_count=2)).cycle(g.ns(11.0), 1, ()))
    assert wide.similar_states == (s2,)  # one cluster of both names, followed by s2
    narrow = graph.engine(config(cluster_window_seconds=1.0, max_perception_name_count=2), ep)
    assert decision_of(narrow.cycle(g.ns(11.0), 1, ())).similar_states == ()
    assert s1 != s2


def test_specific_sequence_chain(graph):
    ep, ids = two_rewards(5.0, -3.0)
    cfg = config(graph="SpecificSEQUENCE")
    made = decision_of(graph(ep, cfg).cycle(g.ns(11.0), 1, ()))
    assert made.outcome == "decide"
    wrong = graph.engine(config(), ep)
    assert decision_of(wrong.cycle(g.ns(11.0), 1, ())).candidates == ()


def test_same_graph_same_result_twice(graph):
    ep, _ = two_rewards(5.0, 2.0)
    first = graph(ep, config()).cycle(g.ns(11.0), 3, (4,))
    second = graph.engine(config(), ep).cycle(g.ns(11.0), 3, (4,))
    assert [encode(e) for e in first.events] == [encode(e) for e in second.events]
    assert first.plan == second.plan


def test_drifted(graph):
    ep, _ = two_rewards()
    engine = graph(ep, config(differ_too_much=0.5))
    assert engine.drifted({"A": 0.5, "B": 1.2}) is False
    assert engine.drifted({"A": 0.5, "B": 1.6}) is True
    assert engine.drifted({"Z": 100.0}) is False
    assert engine.drifted({}) is False


def test_bad_relationship_name_is_refused(graph):
    ep, _ = two_rewards()
    with pytest.raises(ConfigError, match="sequence_rel"):
        graph(ep, config(graph="SEQUENCE>|OTHER"))


def test_a_path_worth_exactly_the_cost_of_doing_nothing_is_not_followed(graph):
    ep, _ = two_rewards(-1.0, -3.0)
    made = decision_of(graph(ep, config()).cycle(g.ns(11.0), 1, ()))
    assert made.best_value == -1.0 and made.chosen is None and made.outcome == "nothing"
