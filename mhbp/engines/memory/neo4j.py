"""The ``neo4j`` backend: the engines read the live graph through the named queries of ``mhbp/cypher/``.

The graph must hold every event up to the one before a read; the live projector is the only
writer, so :meth:`Neo4jMemory.sync` asks it to catch up (``sync``, given by the caller: today
the live projector's flush). The newest readings (``getCurrentState`` and the drift check) are
kept from the events the agent emits, so they are never re-read.

A Decision cycle's reads take a round trip for each step the data depends on, each what Neo4j
does well; the clustering and the path walk, which depend only on what was read, run here:

1. ``decision_cycle_readings`` (:meth:`Neo4jMemory.decision_inputs`): the similar readings, a range
   seek per perception name on the ``(run, name, value)`` index (and the action count);
2. ``decision_cycle_chains``: for the ranked clusters, the State after each (a seek on the
   ``(run, t_ns)`` index), the best ``max_similar`` of them, and the chain from each as two ordered
   lists along the State and Reward time indexes; merged here, they are the chain from the start
   (it is linear in time), walked by :func:`~projections.episode_memory.walk.chain_paths` exactly as
   the in-process memory walks its own (no path expansion on the server), each path's next State
   taken from the same list, with the creation times of its macro-actions (the closing step).
   Only when fewer than ``max_similar`` States follow the first chunk of ranked clusters is a
   further chunk asked for;
3. only when the cycle decides, ``decision_plan_nodes`` (:meth:`Neo4jMemory.plan_nodes`): the
   States and Actions of the chosen plan, by id.

The chain's relationship type is the run header's ``graph.sequence_rel`` (the memory is fed the
header with every other event), as for the in-process memory.

This module is the boundary: the server's rows become the typed records of
:mod:`projections.episode_memory.records` here, once (an Action's ``calls`` JSON is parsed here),
and nothing above it sees a row.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from typing import Any

import msgspec

from mhbp.actions.macro import parse_calls_json
from mhbp.engines import similarity as _similarity
from mhbp.engines.memory.base import DecisionInputs, DecisionRequest
from mhbp.engines.memory.gather import gather
from mhbp.errors import GraphError
from mhbp.graphdb.read import GraphReader
from projections.episode_memory import PerceptionWindow
from projections.episode_memory.episode import CHAIN_RELS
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
from projections.episode_memory.walk import Segment, chain_paths, next_state_in
from recorders.events import Event, MicroCall, PerceptionRecorded, RunStarted

Row = Any
"""A ``neo4j.Record`` of a named statement (``row["column"]``): it never leaves this module."""

CALLS_CACHE = 4096
"""Parsed ``calls`` texts kept (an Action never changes; a plan's actions recur cycle after cycle)."""


class Neo4jMemory:
    """Reads one run's graph; see the module docstring."""

    def __init__(self, graph: GraphReader, sync: Callable[[], None], window: int = 100) -> None:
        self.graph = graph
        self._sync = sync
        self.window = PerceptionWindow(window)
        self.round_trips = 0
        """Statements sent to the server (for tests and benchmarks) ..."""
        self.statements: Counter[str] = Counter()
        """... and how many of each, by name."""
        self._calls: dict[str, tuple[MicroCall, ...]] = {}
        self.sequence_rel = CHAIN_RELS[0]
        """The run's chain relationship type (``graph.sequence_rel`` of its header)."""

    @property
    def run_id(self) -> str:
        return self.graph.run_id

    def process_event(self, index: int, event: Event) -> None:
        if isinstance(event, RunStarted):
            self.window = PerceptionWindow(self.window.capacity)
            self.sequence_rel = ((event.config or {}).get("graph") or {}).get("sequence_rel", CHAIN_RELS[0])
        elif isinstance(event, PerceptionRecorded):
            self.window.add(Reading(event.perception_id, event.name, float(event.value), event.t_ns))

    def sync(self) -> None:
        self._sync()

    def _query(self, name: str, **params: Any) -> list[Row]:
        """The rows (``neo4j.Record``: ``row["column"]``) of one named statement, one round trip."""
        self.round_trips += 1
        self.statements[name] += 1
        return self.graph.query(name, **params)

    # ------------------------------------------------------------------ the single queries

    def current_perceptions(self, limit: int) -> list[Reading]:
        return self.window.newest(limit)

    def current_perceptions_from_graph(self, limit: int) -> list[Reading]:
        """The same readings as :meth:`current_perceptions`, read from the graph (for tests)."""
        return _convert([r.data() for r in self._query("decision_current_perceptions", limit=limit)], list[Reading])

    def similar_readings(self, current: Sequence[SearchRange], threshold: float, exclude: Sequence[int],
                         limit: int) -> SimilarReadings:
        rows = self._query("decision_similar_readings", current=_ranges(current), threshold=float(threshold),
                           exclude=list(exclude), limit=limit)
        return _convert(rows[0].data(), SimilarReadings) if rows else SimilarReadings()

    def states_after(self, points: Sequence[Key]) -> list[int | None]:
        rows = self._query("decision_states_after",
                           points=[{"key": k, "t_ns": int(t), "id": int(i)} for k, (t, i) in enumerate(points)])
        found = {int(r["key"]): int(r["id"]) for r in rows}
        return [found.get(k) for k in range(len(points))]

    def paths(self, starts: Sequence[int], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[Path]:
        if rel_filter != f"{self.sequence_rel}>" or not starts:
            return []
        row = self._query("decision_chain_from", starts=[int(s) for s in starts], max_hops=max_hops)[0]
        segments, created = _segments(row["starts"], row["created"])
        return chain_paths(segments, max_hops, cost_per_step, max_paths, _next_state(created))

    def plan_nodes(self, state_ids: Sequence[int], action_ids: Sequence[int]) -> PlanNodes:
        states, actions = sorted({int(i) for i in state_ids}), sorted({int(i) for i in action_ids})
        if not states and not actions:
            return PlanNodes()
        row = self._query("decision_plan_nodes", state_ids=states, action_ids=actions)[0]
        return PlanNodes({int(v[0]): _state(*v) for v in row["states"]},
                         {int(v[0]): self._action(*v) for v in row["actions"]})

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[ChainNode]:
        rows = self._query("memory_chain_after", t_ns=int(t_ns), id=int(node_id), limit=max(0, int(limit)))
        return [_chain_node(r) for r in rows]

    def action_count(self, direction: str | None = None) -> int:
        rows = self._query("engine_action_count", direction=direction)
        return int(rows[0]["n"]) if rows else 0

    def action_at(self, offset: int, direction: str | None = None) -> Action | None:
        if offset < 0:  # as the in-process memory: no Action before the first (SKIP refuses -1)
            return None
        rows = self._query("engine_action_at", offset=offset, direction=direction)
        if not rows:
            return None
        r = rows[0]
        return self._action(r["id"], r["t_ns"], r["calls"], r["cost"], r["direction"])

    def perception_names(self) -> int:
        rows = self._query("engine_distinct_perception_names")
        return int(rows[0]["names"]) if rows else 0

    # ------------------------------------------------------------------ a cycle in three round trips

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        """What :func:`~mhbp.engines.memory.gather.gather` composes, in two round trips (see the module text)."""
        r = request
        if not r.current:
            return DecisionInputs(action_count=min(2, self.action_count()))
        row = self._query("decision_cycle_readings", current=_ranges(r.current), threshold=float(r.threshold),
                          exclude=list(r.exclude), limit=r.limit)[0]
        count = int(row["action_count"])
        ranked = _similarity.ranked_points(row["ids"], row["names"], row["times"], r.window_ns, r.min_names)
        similar, paths = self._similar_paths(ranked, r)
        return DecisionInputs(similar=tuple(similar), paths=tuple(paths), action_count=count)

    def _similar_paths(self, ranked: list[Key], r: DecisionRequest) -> tuple[list[int], list[Path]]:
        """The similar States (``gather.pick_ranked``'s, a chunk of ranked points a round trip) and
        the paths of the chain from each (none when the run's chain is not of ``r.rel_filter``'s type)."""
        picked: list[int] = []
        segments: list[Segment] = []
        created: dict[int, int] = {}
        chunk = max(2 * r.max_similar, 16)
        for start in range(0, len(ranked), chunk):
            row = self._query("decision_cycle_chains", points=[list(p) for p in ranked[start:start + chunk]],
                              state_id=r.state_id, picked=picked, want=r.max_similar - len(picked),
                              max_hops=r.max_hops)[0]
            found, times = _segments(row["starts"], row["created"], first_rank=len(picked))
            picked.extend(seg.nodes[0].id for seg in found)
            segments.extend(found)
            created.update(times)
            if len(picked) >= r.max_similar:
                break
        if not picked or r.rel_filter != f"{self.sequence_rel}>":
            return picked, []
        return picked, chain_paths(segments, r.max_hops, r.cost_per_step, r.max_paths, _next_state(created))

    def _action(self, aid: Any, t_ns: Any, calls: Any, cost: Any, direction: Any) -> Action:
        """An Action node's values: its ``calls`` JSON (thesis fig. 15, as the projector stored it)
        parsed here, once per distinct text."""
        parsed = self._calls.get(calls) if isinstance(calls, str) else None
        if parsed is None:
            parsed = parse_calls_json(calls, f"Action {aid}: 'calls'", error=GraphError, strict=False)
            if len(self._calls) >= CALLS_CACHE:
                self._calls.clear()
            self._calls[calls] = parsed
        return Action(id=int(aid), t_ns=int(t_ns), calls=parsed, cost=float(cost or 0.0),
                      direction=str(direction or "out"))

    def decision_inputs_composed(self, request: DecisionRequest) -> DecisionInputs:
        """The same as :meth:`decision_inputs` from the single queries, several round trips (for tests)."""
        return gather(self, request)


# ---------------------------------------------------------------------- rows → records


def _convert(value: Any, kind: Any) -> Any:
    """Server values → ``kind``, types checked (a graph with a wrong type is refused by name)."""
    try:
        return msgspec.convert(value, kind)
    except msgspec.ValidationError as exc:
        raise GraphError(f"the graph answered a {getattr(kind, '__name__', kind)} that does not fit: {exc}",
                         hint="re-project the run's log (mhbp project) so the graph holds what the events say") from None


def _ranges(current: Sequence[SearchRange]) -> list[dict[str, Any]]:
    return msgspec.to_builtins(list(current))


def _state(sid: Any, t_ns: Any, names: Any, values: Any, action_ids: Any) -> State:
    return State(id=int(sid), t_ns=int(t_ns), names=tuple(names or ()), values=tuple(float(v) for v in values or ()),
                 action_ids=tuple(action_ids or ()))


def _chain_node(r: Row) -> ChainNode:
    if r["kind"] == "Reward":
        return Reward(id=int(r["id"]), t_ns=int(r["t_ns"]), value=float(r["value"]), source=str(r["source"] or ""),
                      action_id=r["action_id"])
    return _state(r["id"], r["t_ns"], r["names"], r["values"], r["action_ids"])


def _segments(starts: list[Any], created: list[Any], first_rank: int | None = None) -> tuple[list[Segment], dict[int, int]]:
    """The chains of a ``decision_cycle_chains`` / ``decision_chain_from`` answer: each start's two
    ordered lists (an entry ``[rank, id, states, rewards]``) merged in ``(t_ns, id)`` order (the walk
    reads only ids, times, action ids and reward values, so the States here carry no perception
    values), in rank order, ranked from ``first_rank`` (None: the entries' own ranks); and the
    closing actions' creation times by id."""
    segments = []
    for at, (own, _, states, rewards) in enumerate(sorted(starts, key=_first)):
        rank = int(own) if first_rank is None else first_rank + at
        segments.append(Segment(rank, _merged(states, rewards)))
    return segments, {int(a): int(t) for a, t in created}


def _first(entry: list[Any]) -> Any:
    return entry[0]


def _merged(states: list[Any], rewards: list[Any]) -> list[ChainNode]:
    """Two lists in ``(t_ns, id)`` order (``[id, t_ns, action_ids]``, ``[id, t_ns, value, action_id]``) as one."""
    nodes: list[ChainNode] = []
    i = j = 0
    while i < len(states) or j < len(rewards):
        if j == len(rewards) or (i < len(states) and (states[i][1], states[i][0]) < (rewards[j][1], rewards[j][0])):
            sid, t, actions = states[i]
            nodes.append(State(id=sid, t_ns=t, action_ids=tuple(actions)))
            i += 1
        else:
            rid, t, value, action = rewards[j]
            nodes.append(Reward(id=rid, t_ns=t, value=float(value), action_id=action))
            j += 1
    return nodes


def _next_state(created: dict[int, int]) -> Callable[[Segment, int], NextState | None]:
    """The walk's next-State finder over a merged list, with the closing actions' times from ``created``."""
    lookup = created.get

    def find(segment: Segment, position: int) -> NextState | None:
        return next_state_in(segment.nodes, position, lookup)

    return find
