"""The in-process episode memory: the Decision Engine's read model, built from the events.

A projector like the graph projector (same ``handles``, ``process_event`` and tracking
position), but it applies each event at once into plain Python and numpy structures, so after
event *k* it holds exactly what projecting the first *k* events builds, with nothing to flush:

* Actions by id (:class:`~projections.episode_memory.records.Action`, with the event's own
  ``MicroCall`` tuple), in id order per direction;
* Perception readings per name sorted by value (:class:`~projections.episode_memory.readings.ReadingIndex`)
  and the newest ones in time order (:class:`~projections.episode_memory.window.PerceptionWindow`);
* States and Rewards by id, and the State/Reward chain: every State and Reward in ``(t_ns, id)``
  order, which is exactly the graph projector's ``SEQUENCE`` / ``SpecificSEQUENCE`` chain (it
  appends in that order and inserts late nodes at their place). Forward in time the chain is a
  DAG, so a bounded forward walk is an acyclic path, as APOC's ``NODE_PATH`` uniqueness asks.

Every query method answers what the ``mhbp/cypher/`` statement of the same name answers, record
for record and in the same order, as the typed records of :mod:`projections.episode_memory.records`.
The records are the memory's own objects, shared between answers: they are frozen.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

from recorders.events import (
    Event,
    FeedbackGiven,
    MacroActionCreated,
    PerceptionRecorded,
    RunStarted,
    StateCreated,
)

from mhbp.errors import LogError
from projections.base import check_header
from projections.episode_memory.readings import ReadingIndex
from projections.episode_memory.records import (
    Action,
    ChainNode,
    Key,
    NextState,
    Path,
    PlanNodes,
    Reading,
    Reward,
    SearchRange,
    SimilarReadings,
    State,
)
from projections.episode_memory.walk import Segment, chain_paths
from projections.episode_memory.window import PerceptionWindow

CHAIN_RELS = ("SEQUENCE", "SpecificSEQUENCE")
"""The chain's relationship types (``graph.sequence_rel``); the default is the first."""


def state_of(event: StateCreated) -> State:
    """The State record of a ``StateCreated`` event (values in name order, as the graph stores them)."""
    names = tuple(sorted(event.values))
    return State(id=event.state_id, t_ns=event.t_ns, names=names, values=tuple(float(event.values[n]) for n in names),
                 action_ids=tuple(event.action_ids))


class EpisodeMemoryProjector:
    """Events → the in-process episode memory of one run (see the module docstring)."""

    handles = frozenset(
        {RunStarted.KIND, MacroActionCreated.KIND, PerceptionRecorded.KIND, FeedbackGiven.KIND, StateCreated.KIND}
    )

    def __init__(self, window: int = 100) -> None:
        self.window_size = window
        self.run_id: str | None = None
        self.sequence_rel = CHAIN_RELS[0]
        self._applied = -1
        self._reset()

    def _reset(self) -> None:
        self.readings = ReadingIndex()
        self.window = PerceptionWindow(self.window_size)
        self._actions: dict[int, Action] = {}
        self._action_order: dict[str | None, list[int]] = {None: []}
        self._states: dict[int, State] = {}
        self._state_keys: list[Key] = []
        self._rewards: dict[int, Reward] = {}
        self._chain: list[Key] = []
        """Every State and Reward key in ``(t_ns, id)`` order ..."""
        self._chain_nodes: list[ChainNode] = []
        """... and the node of each, in the same order."""

    # ------------------------------------------------------------------ Projector contract

    def process_event(self, index: int, event: Event) -> None:
        """Apply one event; an index at or below the position is skipped."""
        if isinstance(event, RunStarted):
            self._start(index, event)
        if self.run_id is None:
            raise LogError(f"event {index} ({event.KIND}) came before the run header")
        if index <= self._applied:
            return
        self._applied = index
        if isinstance(event, PerceptionRecorded):
            reading = Reading(event.perception_id, event.name, float(event.value), event.t_ns)
            self.readings.add(reading.name, reading.value, reading.t_ns, reading.id)
            self.window.add(reading)
        elif isinstance(event, StateCreated):
            state = state_of(event)
            self._states[state.id] = state
            _insert(self._state_keys, (state.t_ns, state.id))
            self._link(state)
        elif isinstance(event, FeedbackGiven):
            reward = Reward(id=event.reward_id, t_ns=event.t_ns, value=float(event.value), source=event.source,
                            action_id=event.action_id)
            self._rewards[reward.id] = reward
            self._link(reward)
        elif isinstance(event, MacroActionCreated):
            self._actions[event.action_id] = Action(id=event.action_id, t_ns=event.t_ns, calls=tuple(event.calls),
                                                    cost=float(event.cost), direction=event.direction)
            for direction in (None, event.direction):
                _insert(self._action_order.setdefault(direction, []), event.action_id)

    def flush(self) -> None:
        """Nothing to do: every event is applied when it is processed."""

    def position(self, run_id: str) -> int | None:
        """Index of the last applied event of ``run_id``, None if it was never fed."""
        return self._applied if run_id == self.run_id and self._applied >= 0 else None

    def _start(self, index: int, header: RunStarted) -> None:
        if header.run_id == self.run_id:
            return
        where = f"run header of {header.run_id!r} (event {index})"
        check_header(header, where)
        rel = ((header.config or {}).get("graph") or {}).get("sequence_rel", CHAIN_RELS[0])
        if rel not in CHAIN_RELS:
            raise LogError(f"{where}: graph.sequence_rel is {rel!r}; it must be 'SEQUENCE' or 'SpecificSEQUENCE'")
        self.run_id, self.sequence_rel, self._applied = header.run_id, rel, -1
        self._reset()

    def _link(self, node: ChainNode) -> None:
        key = (node.t_ns, node.id)
        chain = self._chain
        if not chain or key > chain[-1]:
            chain.append(key)
            self._chain_nodes.append(node)
        else:  # a node logged after a later one goes to its place
            at = bisect.bisect_left(chain, key)
            chain.insert(at, key)
            self._chain_nodes.insert(at, node)

    # ------------------------------------------------------------------ queries (cypher/ names)

    def current_perceptions(self, limit: int) -> list[Reading]:
        """``decision_current_perceptions``: the newest ``limit`` readings, newest first."""
        return self.window.newest(limit)

    def similar_readings(self, current: Sequence[SearchRange], threshold: float, exclude: Sequence[int],
                         limit: int) -> SimilarReadings:
        """``decision_similar_readings``."""
        return self.readings.similar(current, threshold, exclude, limit)

    def states_after(self, points: Sequence[Key]) -> list[int | None]:
        """``decision_states_after``: for each point ``(t_ns, id)`` the first State strictly after
        it, or None."""
        keys = self._state_keys
        out: list[int | None] = []
        for point in points:
            at = bisect.bisect_right(keys, (int(point[0]), int(point[1])))
            out.append(keys[at][1] if at < len(keys) else None)
        return out

    def paths(self, starts: Sequence[int], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[Path]:
        """``decision_paths``: forward chain paths from the start States (rank = position in
        ``starts``) to Rewards, at most ``max_hops`` steps, the best ``max_paths`` by (value desc,
        rank, steps, node ids)."""
        if rel_filter != f"{self.sequence_rel}>":
            return []
        segments = []
        for rank, sid in enumerate(starts):
            state = self._states.get(int(sid))
            if state is None:
                continue
            at = bisect.bisect_left(self._chain, (state.t_ns, state.id))
            segments.append(Segment(rank, self._chain_nodes[at:at + 1 + max_hops]))
        return chain_paths(segments, max_hops, cost_per_step, max_paths, self._next_state)

    def _next_state(self, segment: Segment, position: int) -> NextState | None:
        """The first State after the node at ``position`` of ``segment``."""
        node = segment.nodes[position]
        nxt = bisect.bisect_right(self._state_keys, (node.t_ns, node.id))
        if nxt >= len(self._state_keys):
            return None
        state = self._states[self._state_keys[nxt][1]]
        return NextState(state.id, state.action_ids, tuple(self._created(a) for a in state.action_ids))

    def _created(self, action_id: int) -> int | None:
        action = self._actions.get(action_id)
        return action.t_ns if action is not None else None

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[ChainNode]:
        """``memory_chain_after``: the chain's States and Rewards strictly after ``(t_ns, node_id)``,
        at most ``limit``, in ``(t_ns, id)`` order."""
        at = bisect.bisect_right(self._chain, (int(t_ns), int(node_id)))
        return self._chain_nodes[at:at + max(0, int(limit))]

    def plan_nodes(self, state_ids: Sequence[int], action_ids: Sequence[int]) -> PlanNodes:
        """``decision_plan_nodes``: the given States and Actions (those the memory holds), by id."""
        states = {i: s for i in sorted({int(i) for i in state_ids}) if (s := self._states.get(i)) is not None}
        actions = {i: a for i in sorted({int(i) for i in action_ids}) if (a := self._actions.get(i)) is not None}
        return PlanNodes(states, actions)

    def action_count(self, direction: str | None = None) -> int:
        """``engine_action_count``: Actions in memory (of ``direction`` when given)."""
        return len(self._action_order.get(direction, ()))

    def action_at(self, offset: int, direction: str | None = None) -> Action | None:
        """``engine_action_at``: the Action at ``offset`` in id order, or None."""
        order = self._action_order.get(direction, [])
        if not 0 <= offset < len(order):
            return None
        return self._actions[order[offset]]

    def perception_names(self) -> int:
        """``engine_distinct_perception_names``: distinct perception names perceived."""
        return self.readings.names

    def sizes(self) -> dict[str, int]:
        """Nodes held per label (for benchmarks and tests)."""
        return {"Action": len(self._actions), "Perception": len(self.readings), "State": len(self._states),
                "Reward": len(self._rewards)}


def _insert(keys: list, key: object) -> None:
    """Insert into an ascending list; appending when it is the largest (the usual case)."""
    if not keys or key > keys[-1]:
        keys.append(key)
    else:
        bisect.insort(keys, key)
