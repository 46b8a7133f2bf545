"""The typed records of the episode memory: what its queries answer (``mhbp.engines.memory`` re-exports them).

Both backends answer with these records: the in-process projection stores States, Rewards,
Actions and readings as records when it applies an event and hands out those same objects; the
Neo4j backend converts the server's rows into them once, where they arrive. Nothing above that
boundary sees a database row shape or a JSON string.

They are frozen :class:`msgspec.Struct` s rather than frozen dataclasses: the in-process memory
builds one per event and one per candidate path of every Decision cycle, and a Struct is built
about seven times faster than a frozen dataclass (which sets each field through
``object.__setattr__``) and compared about three times faster; the Neo4j backend turns lists of
row maps into them in one C call (:func:`msgspec.convert`), with their types checked. Sequences
are tuples, so a record can be shared (between queries, and with the memory) without a copy.
"""

from __future__ import annotations

import msgspec

from recorders.events import MicroCall

Key = tuple[int, int]
"""``(t_ns, id)`` of a node: the chain's total order (and a point on it)."""


class Reading(msgspec.Struct, frozen=True):
    """One perception reading (a Perception node)."""

    id: int
    name: str
    value: float
    t_ns: int


class SimilarReadings(msgspec.Struct, frozen=True):
    """The past readings that match a current state (``decision_similar_readings``), newest first
    in ``(t_ns, id)`` order, as three parallel tuples (a cycle may match thousands)."""

    ids: tuple[int, ...] = ()
    names: tuple[str, ...] = ()
    times: tuple[int, ...] = ()

    def __len__(self) -> int:
        return len(self.ids)


class SearchRange(msgspec.Struct, frozen=True):
    """One perception name of the current state to match: its value, and ``[lo, hi]`` = the value ±
    the threshold, widened by a hair so an index seek never drops what the exact test accepts."""

    name: str
    value: float
    lo: float
    hi: float


class State(msgspec.Struct, frozen=True):
    """A State node: the perception values it was made of (parallel, by name) and the
    macro-actions started since the State before it."""

    id: int
    t_ns: int
    names: tuple[str, ...] = ()
    values: tuple[float, ...] = ()
    action_ids: tuple[int, ...] = ()

    def value_map(self) -> dict[str, float]:
        """``{name: value}`` of the State."""
        return dict(zip(self.names, self.values, strict=True))


class Reward(msgspec.Struct, frozen=True):
    """A Reward node (a penalty is a negative value); ``action_id`` is the macro-action that earned it."""

    id: int
    t_ns: int
    value: float
    source: str = ""
    action_id: int | None = None


ChainNode = State | Reward
"""A node of the State/Reward chain (``chain_after``)."""


class Action(msgspec.Struct, frozen=True):
    """An Action node: a macro-action with its micro-action calls (thesis fig. 15)."""

    id: int
    t_ns: int
    calls: tuple[MicroCall, ...]
    cost: float = 0.0
    direction: str = "out"


class NextState(msgspec.Struct, frozen=True):
    """The first State after a path's final Reward: the macro-actions recorded in it include the
    ones during which that Reward arrived (a path's closing step)."""

    id: int
    action_ids: tuple[int, ...] = ()
    created: tuple[int | None, ...] = ()
    """The creation time of each of ``action_ids`` (None for an Action the memory does not hold)."""


class PlanNodes(msgspec.Struct, frozen=True):
    """The States and Actions a chosen plan names, by id (``decision_plan_nodes``)."""

    states: dict[int, State] = msgspec.field(default_factory=dict)
    actions: dict[int, Action] = msgspec.field(default_factory=dict)


class Path(msgspec.Struct, frozen=True):
    """A forward path along the chain from a start State to a Reward (``decision_paths``)."""

    start: int
    rank: int
    """The start's position among the starts asked for."""
    steps: int
    """Relationships along the path."""
    value: float
    """Sum of the path's Rewards (left to right) minus ``steps * cost_per_step``."""
    rewards: tuple[float, ...]
    node_ids: tuple[int, ...]
    """Start first, the final Reward last."""
    action_lists: tuple[tuple[int, ...], ...]
    """The ``action_ids`` of every node after the start (a Reward's is empty)."""
    end_t: int
    """Time of the final Reward."""
    end_action: int | None
    """The final Reward's own macro-action."""
    next_state: NextState | None
    """The first State after the final Reward, None at the end of the chain."""
