"""The ``neo4j`` backend: the engines read the live graph through the named queries of ``mhbp/cypher/``.

The graph must hold every event up to the one before a read; the live projector is the only
writer, so :meth:`Neo4jMemory.sync` asks it to catch up (``sync``, given by the caller: today
the live projector's flush). The newest readings (``getCurrentState`` and the drift check) are
kept from the events the agent emits, so they are never re-read; a Decision cycle's other reads
are one statement (``decision_cycle``), one round trip.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from mhbp.engines.memory.base import DecisionInputs, DecisionRequest
from mhbp.engines.memory.gather import gather
from mhbp.graphdb.read import GraphReader
from projections.memory import PerceptionWindow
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
            self.window.add(event.perception_id, event.name, float(event.value), event.t_ns)

    def sync(self) -> None:
        self._sync()

    def _query(self, name: str, **params: Any) -> list[dict[str, Any]]:
        self.round_trips += 1
        return self.graph.query(name, **params)

    # ------------------------------------------------------------------ the single queries

    def current_perceptions(self, limit: int) -> list[dict[str, Any]]:
        return self.window.newest(limit)

    def current_perceptions_from_graph(self, limit: int) -> list[dict[str, Any]]:
        """The same rows as :meth:`current_perceptions`, read from the graph (for tests)."""
        return self._query("decision_current_perceptions", limit=limit)

    def similar_readings(self, current: list[dict[str, Any]], threshold: float, exclude: list[int],
                         limit: int) -> dict[str, list]:
        rows = self._query("decision_similar_readings", current=current, threshold=float(threshold),
                           exclude=list(exclude), limit=limit)
        return rows[0] if rows else {"ids": [], "names": [], "times": []}

    def states_after(self, points: list[dict[str, Any]]) -> list[dict[str, Any]]:
        rows = self._query("decision_states_after", points=points)
        return [{**r, "action_ids": list(r["action_ids"] or [])} for r in rows]

    def paths(self, starts: list[dict[str, Any]], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[dict[str, Any]]:
        rows = self._query("decision_paths", starts=starts, rel_filter=rel_filter, max_hops=max_hops,
                           cost_per_step=float(cost_per_step), max_paths=max_paths)
        return [_path_row(r) for r in rows]

    def state_values(self, ids: list[int]) -> list[dict[str, Any]]:
        rows = self._query("decision_state_values", ids=list(ids))
        return [{"id": r["id"], "names": list(r["names"] or []), "values": list(r["values"] or [])} for r in rows]

    def actions(self, ids: list[int]) -> list[dict[str, Any]]:
        return self._query("decision_actions", ids=list(ids))

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[dict[str, Any]]:
        rows = self._query("memory_chain_after", t_ns=int(t_ns), id=int(node_id), limit=max(0, int(limit)))
        return [{**r, "names": list(r["names"] or []), "values": list(r["values"] or []),
                 "action_ids": list(r["action_ids"] or [])} for r in rows]

    def action_count(self, direction: str | None = None) -> int:
        rows = self._query("engine_action_count", direction=direction)
        return int(rows[0]["n"]) if rows else 0

    def action_at(self, offset: int, direction: str | None = None) -> dict[str, Any] | None:
        if offset < 0:  # as the in-process memory: no Action before the first (SKIP refuses -1)
            return None
        rows = self._query("engine_action_at", offset=offset, direction=direction)
        return rows[0] if rows else None

    def perception_names(self) -> int:
        rows = self._query("engine_distinct_perception_names")
        return int(rows[0]["names"]) if rows else 0

    # ------------------------------------------------------------------ a cycle in one statement

    def decision_inputs(self, request: DecisionRequest) -> DecisionInputs:
        """``mhbp/cypher/decision_cycle``: what :func:`~mhbp.engines.memory.gather.gather` composes, in one statement."""
        r = request
        rows = self._query(
            "decision_cycle", current=r.current, threshold=float(r.threshold), exclude=list(r.exclude), limit=r.limit,
            window_ns=r.window_ns, min_names=r.min_names, max_similar=r.max_similar, state_id=r.state_id,
            rel_filter=r.rel_filter, max_hops=r.max_hops, cost_per_step=float(r.cost_per_step), max_paths=r.max_paths,
        )
        row = rows[0]
        similar = [int(s) for s in row["similar"]] if r.current else []
        if not similar:
            return DecisionInputs(similar=similar, action_count=int(row["action_count"]))
        return DecisionInputs(
            similar=similar,
            paths=[_path_row(p) for p in row["paths"]],
            state_values={int(s["id"]): {"id": s["id"], "names": list(s["names"] or []), "values": list(s["values"] or [])}
                          for s in row["states"]},
            actions={int(a["id"]): a for a in row["actions"]},
            action_count=int(row["action_count"]),
        )

    def decision_inputs_composed(self, request: DecisionRequest) -> DecisionInputs:
        """The same as :meth:`decision_inputs` from the single queries, several round trips (for tests)."""
        return gather(self, request)


def _path_row(r: dict[str, Any]) -> dict[str, Any]:
    """A ``decision_paths`` row with the placeholder ``[null, null]`` pairs of an empty match dropped."""
    return {
        **r,
        "action_lists": [list(a) for a in r["action_lists"]],
        "next_actions": list(r["next_actions"] or []),
        "next_action_times": [[int(a), int(t)] for a, t in r["next_action_times"] if a is not None],
    }
