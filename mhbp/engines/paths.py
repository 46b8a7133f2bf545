"""Pure logic of path valuation and plan building (thesis fig. 39, experiments 3 and 9).

A path runs along the State/Reward chain from a similar past State to a Reward. Its value is the
sum of the Reward values on it minus ``steps * cost_per_step`` (experiment 3); the best one is
followed only if its value beats the cost of doing nothing.

The macro-actions a path replays are the ``action_ids`` of the States after its start, in chain
order, and then the *closing* macro-actions: those during which the final Reward arrived. They
are recorded in the first State after that Reward (the actions started since the previous State),
keeping only Actions created no later than the Reward; without such a State, the Reward's own
``action_id`` (pain, painless moves) is used. Without the closing step a path that ends in a
Reward would never replay the action that earned it.
"""

from __future__ import annotations

from collections.abc import Sequence

from projections.episode_memory.records import Path
from recorders.events import CandidatePath

Step = tuple[int, "int | None"]
"""``(original action id, id of the State that followed it in the past, or None)``."""


def path_value(rewards: Sequence[float], steps: int, cost_per_step: float) -> float:
    """Sum of rewards (left to right, like the query) minus ``steps * cost_per_step``."""
    total = 0.0
    for value in rewards:
        total = total + value
    return total - steps * cost_per_step


def plan_steps(path: Path) -> list[Step]:
    """The :data:`Step` list of one path (see the module text)."""
    steps: list[Step] = []
    seen: set[int] = set()
    # action_lists holds the action_ids of every node after the start (Rewards have none)
    for node, node_actions in zip(path.node_ids[1:], path.action_lists, strict=True):
        for action in node_actions:
            if action not in seen:
                seen.add(action)
                steps.append((action, node))
    nxt = path.next_state
    if nxt is not None:
        for action, created in zip(nxt.action_ids, nxt.created, strict=True):
            if action not in seen and created is not None and created <= path.end_t:
                seen.add(action)
                steps.append((action, nxt.id))
    else:
        own = path.end_action
        if own is not None and own not in seen:
            steps.append((own, None))
    return steps


def candidate(path: Path, steps: Sequence[Step], cost_per_step: float) -> CandidatePath:
    """The :class:`CandidatePath` of one path, valued in Python."""
    return CandidatePath(
        start_state=path.start,
        node_ids=path.node_ids,
        rewards=path.rewards,
        steps=path.steps,
        value=path_value(path.rewards, path.steps, cost_per_step),
        action_ids=tuple(a for a, _ in steps),
    )


def order_key(path: CandidatePath, rank: int) -> tuple:
    """Total order of candidates: value desc, start rank, steps, node ids (as the query)."""
    return (-path.value, rank, path.steps, path.node_ids)


THRESHOLD_READINGS = ("pseudocode", "prose")
"""``decision.threshold_reading``: how the cost of doing nothing becomes the decision threshold."""


def threshold(cost_of_doing_nothing: float, reading: str) -> float:
    """The value a path must beat: fig. 39's ``pathsMaxValue = -costOfDoingNothing`` (``pseudocode``)
    or the cost of doing nothing itself (``prose``)."""
    return -cost_of_doing_nothing if reading == "pseudocode" else cost_of_doing_nothing


def choose(candidates: Sequence[CandidatePath], threshold: float) -> int | None:
    """Index of the first (best) candidate that replays something and beats the threshold."""
    for index, path in enumerate(candidates):
        if path.action_ids and path.value > threshold:
            return index
        if path.value <= threshold:
            return None
    return None
