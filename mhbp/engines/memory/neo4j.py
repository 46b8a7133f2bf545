"""The ``neo4j`` backend: the engines read the live graph through the named queries of ``mhbp/cypher/``.

The graph must hold every event up to the one before a read; the live projector is the only
writer, so :meth:`Neo4jMemory.sync` asks it to catch up (``sync``, given by the caller: today
the live projector's flush). The newest readings (``getCurrentState`` and the drift check) are
kept from the events the agent emits, so they are never re-read; a Decision cycle's other reads
are one statement (``decision_cycle``), one round trip.

This module is the boundary: the server's rows become the typed records of
:mod:`projections.episode_memory.records` here, once (an Action's ``calls`` JSON is parsed here),
and nothing above it sees a row.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import msgspec

from mhbp.actions.macro import parse_calls_json
from mhbp.engines.memory.base import DecisionInputs, DecisionRequest
from mhbp.engines.memory.gather import gather
from mhbp.errors import GraphError
from mhbp.graphdb.read import GraphReader
from projections.episode_memory import PerceptionWindow
from projections.episode_memory.records import (
    Action,
    ChainNode,
    Key,
    NextState,
    Path,
    Reading,
    Reward,
    SearchRange,
    SimilarReadings,
    State,
)
from recorders.events import Event, PerceptionRecorded, RunStarted


class Neo4jMemory:
    """Reads one run's graph; see the module docstring."""

    def __init__(self, graph: GraphReader, sync: Callable[[], None], window: int = 100) -> None:
        self.graph = graph
        self._sync = sync
        self.window = PerceptionWindow(window)
        self.round_trips = 0
        """Statements sent to the server (for tests and benchmarks)."""

    @property
    def run_id(self) -> str:
        return self.graph.run_id

    def process_event(self, index: int, event: Event) -> None:
        if isinstance(event, RunStarted):
            self.window = PerceptionWindow(self.window.capacity)
        elif isinstance(event, PerceptionRecorded):
            self.window.add(Reading(event.perception_id, event.name, float(event.value), event.t_ns))

    def sync(self) -> None:
        self._sync()

    def _query(self, name: str, **params: Any) -> list[dict[str, Any]]:
        self.round_trips += 1
        return self.graph.query(name, **params)

    # ------------------------------------------------------------------ the single queries

    def current_perceptions(self, limit: int) -> list[Reading]:
        return self.window.newest(limit)

    def current_perceptions_from_graph(self, limit: int) -> list[Reading]:
        """The same readings as :meth:`current_perceptions`, read from the graph (for tests)."""
        return _convert(self._query("decision_current_perceptions", limit=limit), list[Reading])

    def similar_readings(self, current: Sequence[SearchRange], threshold: float, exclude: Sequence[int],
                         limit: int) -> SimilarReadings:
        rows = self._query("decision_similar_readings", current=_ranges(current), threshold=float(threshold),
                           exclude=list(exclude), limit=limit)
        return _convert(rows[0], SimilarReadings) if rows else SimilarReadings()

    def states_after(self, points: Sequence[Key]) -> list[int | None]:
        rows = self._query("decision_states_after",
                           points=[{"key": k, "t_ns": int(t), "id": int(i)} for k, (t, i) in enumerate(points)])
        found = {int(r["key"]): int(r["id"]) for r in rows}
        return [found.get(k) for k in range(len(points))]

    def paths(self, starts: Sequence[int], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[Path]:
        rows = self._query("decision_paths", starts=[{"id": int(s), "rank": r} for r, s in enumerate(starts)],
                           rel_filter=rel_filter, max_hops=max_hops, cost_per_step=float(cost_per_step),
                           max_paths=max_paths)
        return [_path(r) for r in rows]

    def state_values(self, ids: Sequence[int]) -> list[State]:
        return _states(self._query("decision_state_values", ids=sorted({int(i) for i in ids})))

    def actions(self, ids: Sequence[int]) -> list[Action]:
        return [_action(r) for r in self._query("decision_actions", ids=sorted({int(i) for i in ids}))]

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
        return _action(rows[0]) if rows else None

    def perception_names(self) -> int:
        rows = self._query("engine_distinct_perception_names")
        return int(rows[0]["names"]) if rows else 0

    # ------------------------------------------------------------------ a cycle in one statement

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        """``mhbp/cypher/decision_cycle``: what :func:`~mhbp.engines.memory.gather.gather` composes, in one statement."""
        r = request
        rows = self._query(
            "decision_cycle", current=_ranges(r.current), threshold=float(r.threshold), exclude=list(r.exclude),
            limit=r.limit, window_ns=r.window_ns, min_names=r.min_names, max_similar=r.max_similar,
            state_id=r.state_id, rel_filter=r.rel_filter, max_hops=r.max_hops, cost_per_step=float(r.cost_per_step),
            max_paths=r.max_paths,
        )
        row = rows[0]
        similar = tuple(int(s) for s in row["similar"]) if r.current else ()
        if not similar:
            return DecisionInputs(action_count=int(row["action_count"]))
        return DecisionInputs(
            similar=similar,
            paths=tuple(_path(p) for p in row["paths"]),
            states={s.id: s for s in _states(row["states"])},
            actions={a.id: a for a in map(_action, row["actions"])},
            action_count=int(row["action_count"]),
        )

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


def _states(rows: list[dict[str, Any]]) -> list[State]:
    """``{id, t_ns, names, values, action_ids}`` rows (a null list is empty)."""
    return [_state(r) for r in rows]


def _state(r: dict[str, Any]) -> State:
    return State(id=int(r["id"]), t_ns=int(r["t_ns"]), names=tuple(r["names"] or ()),
                 values=tuple(float(v) for v in r["values"] or ()), action_ids=tuple(r["action_ids"] or ()))


def _action(r: dict[str, Any]) -> Action:
    """An Action row: its ``calls`` JSON (thesis fig. 15, as the projector stored it) parsed here."""
    aid = int(r["id"])
    calls = parse_calls_json(r["calls"], f"Action {aid}: 'calls'", error=GraphError, strict=False)
    return Action(id=aid, t_ns=int(r["t_ns"]), calls=calls, cost=float(r["cost"] or 0.0),
                  direction=str(r["direction"] or "out"))


def _chain_node(r: dict[str, Any]) -> ChainNode:
    if r["kind"] == "Reward":
        return Reward(id=int(r["id"]), t_ns=int(r["t_ns"]), value=float(r["value"]), source=str(r["source"] or ""),
                      action_id=r["action_id"])
    return _state(r)


def _path(r: dict[str, Any]) -> Path:
    """A ``decision_paths`` row."""
    nxt = None if r["next_state"] is None else NextState(int(r["next_state"]), tuple(r["next_actions"] or ()))
    return Path(
        start=int(r["start"]), rank=int(r["rank"]), steps=int(r["steps"]), value=float(r["value"]),
        rewards=tuple(float(v) for v in r["rewards"]), node_ids=tuple(r["node_ids"]),
        action_lists=tuple(tuple(a) for a in r["action_lists"]), end_t=int(r["end_t"]),
        end_action=r["end_action"], next_state=nxt,
    )
