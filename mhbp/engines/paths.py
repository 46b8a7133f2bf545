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

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from recorders.events import CandidatePath


@dataclass(frozen=True)
class NextState:
    """The first State after a path's final Reward."""

    id: int
    action_ids: tuple[int, ...]


Step = tuple[int, "int | None"]
"""``(original action id, id of the State that followed it in the past, or None)``."""


def path_value(rewards: Sequence[float], steps: int, cost_per_step: float) -> float:
    """Sum of rewards (left to right, like the query) minus ``steps * cost_per_step``."""
    total = 0.0
    for value in rewards:
        total = total + value
    return total - steps * cost_per_step


def state_values(names: Sequence[str], values: Sequence[float]) -> dict[str, float]:
    """A State node's parallel ``names``/``values`` lists as a dict."""
    return {str(n): float(v) for n, v in zip(names, values, strict=True)}


def plan_steps(row: Mapping[str, Any], next_state: NextState | None, action_times: Mapping[int, int]) -> list[Step]:
    """The :data:`Step` list of one path row of ``decision_paths`` (see the module text)."""
    steps: list[Step] = []
    seen: set[int] = set()
    # action_lists holds the action_ids of every node after the start (Rewards have none)
    for node, actions in zip(row["node_ids"][1:], row["action_lists"], strict=True):
        for action in actions:
            if action not in seen:
                seen.add(action)
                steps.append((int(action), int(node)))
    if next_state is not None:
        for action in next_state.action_ids:
            created = action_times.get(action)
            if action not in seen and created is not None and created <= row["end_t"]:
                seen.add(action)
                steps.append((action, next_state.id))
    else:
        own = row["end_action"]
        if own is not None and own not in seen:
            steps.append((int(own), None))
    return steps


def candidate(row: Mapping[str, Any], steps: Sequence[Step], cost_per_step: float) -> CandidatePath:
    """The :class:`CandidatePath` of one path row, valued in Python."""
    rewards = tuple(float(v) for v in row["rewards"])
    return CandidatePath(
        start_state=int(row["start"]),
        node_ids=tuple(int(n) for n in row["node_ids"]),
        rewards=rewards,
        steps=int(row["steps"]),
        value=path_value(rewards, int(row["steps"]), cost_per_step),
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
