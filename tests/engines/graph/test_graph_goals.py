"""The graph engine's goals, contexts, attention, exploration and memory feed on pure data."""

from __future__ import annotations

import numpy as np
import pytest

from mhbp.engines.graph.attention import Priorities
from mhbp.engines.graph.explore import MARGIN, jump
from mhbp.engines.graph.feed import CHAIN_PAGE, MemoryFeed
from mhbp.engines.graph.goals import NO_CONTEXT, Contexts, GoalPoints
from mhbp.engines.memory import ChainNode, Reading, Reward, State

ARM = ("RArmUsy", "RArmShx", "RArmEly", "RArmElx", "RArmUwy", "RArmMwx")
RANGES = {"RArmUsy": (-1.96, 1.96), "RArmShx": (-1.57, 1.57), "RArmEly": (0.0, 3.14),
          "RArmElx": (-2.35, 0.0), "RArmUwy": (-1.57, 1.57), "RArmMwx": (-1.18, 1.18)}


def v(*xs: float) -> np.ndarray:
    return np.array(xs, dtype=float)


def test_contexts_are_readings_within_a_tolerance() -> None:
    c = Contexts(tolerance=1e-3)
    assert c.id_of([]) == NO_CONTEXT
    a = c.id_of([0.17, -0.7, 1.62])
    b = c.id_of([-0.18, -0.74, 1.68])
    assert (a, b) == (0, 1) and c.id_of([0.1705, -0.7, 1.62]) == a and len(c) == 2
    assert c.id_of([0.17, -0.7, 1.65]) == 2, "3 cm off on one channel is another context"
    assert np.array_equal(c.vector(b), v(-0.18, -0.74, 1.68)) and c.vector(7) is None


def test_the_goal_is_the_point_rewarded_most_per_arrival_per_context() -> None:
    g = GoalPoints(pseudo_count=5.0)
    assert g.goal(0) is None
    once, often = v(0.1, 0.2), v(0.5, 0.6)
    g.arrive(0, once)
    g.reward(0, once, 10.0)  # 10 / (1 + 5)
    assert np.array_equal(g.goal(0), once)
    for _ in range(6):
        g.arrive(0, often)
        g.reward(0, often, 10.0)  # 60 / (6 + 5)
    assert np.array_equal(g.goal(0), often) and g.goal_value(0) == pytest.approx(60 / 11)
    assert g.goal(1) is None, "another context knows nothing yet"
    g.reward(1, v(0.9, 0.9), -2.0)  # pain: never a goal
    assert g.goal(1) is None and g.contexts_with_goals() == [0]


def test_a_reward_passing_by_is_credited_where_the_arm_was_not_where_it_arrived() -> None:
    """A reward credited to a point the arm never arrived at (half-way through a move) counts, and
    arrivals elsewhere do not dilute it."""
    g = GoalPoints(pseudo_count=1.0)
    passed, arrived = v(0.3, 0.0), v(0.6, 0.0)
    g.reward(0, passed, 10.0)
    for _ in range(3):
        g.arrive(0, arrived)
    assert np.array_equal(g.goal(0), passed) and g.goal_value(0) == pytest.approx(10.0)


def test_patience_puts_a_point_out_of_favour_until_it_pays_again() -> None:
    g = GoalPoints(pseudo_count=5.0, patience=3)
    good, backup = v(0.0, 0.0), v(1.0, 1.0)
    for _ in range(10):
        g.arrive(0, good)
        g.reward(0, good, 10.0)
    g.arrive(0, backup)
    g.reward(0, backup, 10.0)
    assert np.array_equal(g.goal(0), good)
    for _ in range(2):
        g.arrive(0, good)
    assert np.array_equal(g.goal(0), good), "two misses in a row: still in favour"
    g.arrive(0, good)
    assert np.array_equal(g.goal(0), backup), "three in a row: the next best point"
    g.reward(0, good, 10.0)
    assert np.array_equal(g.goal(0), good)
    for _ in range(3):
        g.arrive(0, good)
        g.arrive(0, backup)
    assert g.goal(0) is None, "nothing in favour: explore again"


def test_priorities_order_motors_by_their_usual_gap_after_a_reset() -> None:
    p = Priorities(ARM)
    assert p.order() == list(ARM), "no data: the motors' own order"
    for gap in (2.0, 2.4):
        p.observe("RArmShx", -gap)
    p.observe("RArmEly", 1.0)
    p.observe("RArmUwy", 0.1)
    assert p.order()[:3] == ["RArmShx", "RArmEly", "RArmUwy"] and p.priority("RArmShx") == pytest.approx(2.2)
    assert p.order(["RArmUwy", "RArmUsy", "RArmEly"]) == ["RArmEly", "RArmUwy", "RArmUsy"]


@pytest.mark.parametrize("seed", range(5))
def test_a_jump_stays_in_range_and_within_reach(seed: int) -> None:
    rng = np.random.default_rng(seed)
    belief = {m: float(rng.uniform(lo, hi)) for m, (lo, hi) in RANGES.items()}
    for _ in range(50):
        moves = jump(belief, ARM, RANGES, 3, 1.5, rng)
        assert len(moves) == 3 and len({m for m, _ in moves}) == 3
        assert [m for m, _ in moves] == sorted((m for m, _ in moves), key=ARM.index)
        for motor, delta in moves:
            target = belief[motor] + delta
            lo, hi = RANGES[motor]
            assert lo + MARGIN - 1e-9 <= target <= hi - MARGIN + 1e-9 and abs(delta) <= 1.5 + 1e-9
            belief[motor] = target


def test_jumps_are_seeded_and_head_for_another_goal_when_asked() -> None:
    belief = {m: 0.5 * (lo + hi) for m, (lo, hi) in RANGES.items()}
    a = jump(belief, ARM, RANGES, 3, 1.5, np.random.default_rng(7))
    assert a == jump(belief, ARM, RANGES, 3, 1.5, np.random.default_rng(7))
    around = np.array([belief[m] + 0.4 for m in ARM])
    guided = jump(belief, ARM, RANGES, 6, 1.5, np.random.default_rng(1), around=around, near=1.0, spread=0.0)
    assert [round(d, 9) for _, d in guided] == [0.4] * 6
    wild = jump(belief, ARM, RANGES, 6, 1.5, np.random.default_rng(1), around=around, near=0.0, spread=0.0)
    assert [round(d, 9) for _, d in wild] != [0.4] * 6


class FakeMemory:
    """The two memory reads the feed makes, over lists of rows (an in-memory fake of pure logic)."""

    def __init__(self) -> None:
        self.readings: list[Reading] = []
        self.chain: list[ChainNode] = []

    def current_perceptions(self, limit: int) -> list[Reading]:
        return sorted(self.readings, key=lambda r: (r.t_ns, r.id), reverse=True)[:limit]

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[ChainNode]:
        return [r for r in self.chain if (r.t_ns, r.id) > (t_ns, node_id)][:limit]


def test_the_feed_gives_only_what_is_new_oldest_first_as_typed_records() -> None:
    memory = FakeMemory()
    feed = MemoryFeed(memory, window=10)
    memory.readings += [Reading(id=1, name="RArmShx", value=0.5, t_ns=0), Reading(id=2, name="Target.x", value=0.1, t_ns=0)]
    assert feed.readings() == [Reading(id=1, name="RArmShx", value=0.5, t_ns=0), Reading(id=2, name="Target.x", value=0.1, t_ns=0)]
    assert feed.readings() == []
    memory.readings.append(Reading(id=5, name="RArmEly", value=1.0, t_ns=250))
    assert feed.readings() == [Reading(id=5, name="RArmEly", value=1.0, t_ns=250)]
    memory.chain = [State(id=i, t_ns=i, action_ids=(i - 1,)) for i in range(1, CHAIN_PAGE + 3)]
    memory.chain.append(Reward(id=CHAIN_PAGE + 5, t_ns=CHAIN_PAGE + 5, value=10.0, source="task"))
    nodes = list(feed.chain())
    assert len(nodes) == CHAIN_PAGE + 3, "more than one page is read to the end"
    assert nodes[0] == State(id=1, t_ns=1, action_ids=(0,))
    assert nodes[-1] == Reward(id=CHAIN_PAGE + 5, t_ns=CHAIN_PAGE + 5, value=10.0, source="task")
    assert list(feed.chain()) == []


def test_a_reset_forgives_and_the_best_point_ever_stays_known() -> None:
    """A point out of favour in one episode is tried again after the next reset; the best point
    ever (in favour or not) is where a search for the lost goal starts."""
    g = GoalPoints(pseudo_count=1.0, patience=2)
    point = v(0.4, -0.2)
    g.arrive(0, point)
    g.reward(0, point, 10.0)
    g.arrive(0, point)
    g.arrive(0, point)
    assert g.goal(0) is None and np.array_equal(g.best_ever(0), point)
    g.forgive(1)
    assert g.goal(0) is None, "forgiving another context changes nothing here"
    g.forgive(0)
    assert np.array_equal(g.goal(0), point)
    assert g.best_ever(5) is None
