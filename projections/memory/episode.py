"""The in-process episode memory: the Decision Engine's read model, built from the events.

A projector like the graph projector (same ``handles``, ``process_event`` and tracking
position), but it applies each event at once into plain Python and numpy structures, so after
event *k* it holds exactly what projecting the first *k* events builds, with nothing to flush:

* Actions by id (with their ``calls`` JSON, as the graph stores it), in id order per direction;
* Perception readings per name sorted by value (:class:`~projections.memory.readings.ReadingIndex`)
  and the newest ones in time order (:class:`~projections.memory.window.PerceptionWindow`);
* States and Rewards by id, and the State/Reward chain: every State and Reward in ``(t_ns, id)``
  order, which is exactly the graph projector's ``SEQUENCE`` / ``SpecificSEQUENCE`` chain (it
  appends in that order and inserts late nodes at their place). Forward in time the chain is a
  DAG, so a bounded forward walk is an acyclic path, as APOC's ``NODE_PATH`` uniqueness asks.

Every query method answers what the ``mhbp/cypher/`` statement of the same name answers, row for row
and in the same order (the Cypher rows normalised: no ``[null, null]`` placeholder pairs).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Any

from recorders.events import (
    Event,
    FeedbackGiven,
    MacroActionCreated,
    PerceptionRecorded,
    RunStarted,
    StateCreated,
)

from mhbp.errors import LogError
from projections import rows as _rows
from projections.base import check_header
from projections.memory.readings import ReadingIndex
from projections.memory.window import PerceptionWindow

CHAIN_RELS = ("SEQUENCE", "SpecificSEQUENCE")
"""The chain's relationship types (``graph.sequence_rel``); the default is the first."""

Key = tuple[int, int]


@dataclass(frozen=True)
class _State:
    t_ns: int
    names: list[str]
    values: list[float]
    action_ids: list[int]


@dataclass(frozen=True)
class _Reward:
    t_ns: int
    value: float
    action_id: int | None
    source: str = ""


@dataclass(frozen=True)
class _Action:
    t_ns: int
    calls: str
    cost: float
    direction: str


class MemoryProjector:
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
        self._actions: dict[int, _Action] = {}
        self._action_order: dict[str | None, list[int]] = {None: []}
        self._states: dict[int, _State] = {}
        self._state_keys: list[Key] = []
        self._rewards: dict[int, _Reward] = {}
        self._chain: list[Key] = []
        self._chain_key: dict[int, Key] = {}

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
            value = float(event.value)
            self.readings.add(event.name, value, event.t_ns, event.perception_id)
            self.window.add(event.perception_id, event.name, value, event.t_ns)
        elif isinstance(event, StateCreated):
            row = _rows.state_row(event)
            key = (event.t_ns, event.state_id)
            self._states[event.state_id] = _State(event.t_ns, row["names"], row["values"], row["action_ids"])
            _insert(self._state_keys, key)
            self._link(key)
        elif isinstance(event, FeedbackGiven):
            self._rewards[event.reward_id] = _Reward(event.t_ns, float(event.value), event.action_id, event.source)
            self._link((event.t_ns, event.reward_id))
        elif isinstance(event, MacroActionCreated):
            self._actions[event.action_id] = _Action(
                event.t_ns, _rows.calls_json(event.calls), float(event.cost), event.direction
            )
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

    def _link(self, key: Key) -> None:
        self._chain_key[key[1]] = key
        _insert(self._chain, key)

    # ------------------------------------------------------------------ queries (cypher/ names)

    def current_perceptions(self, limit: int) -> list[dict[str, Any]]:
        """``decision_current_perceptions``: the newest ``limit`` readings, newest first."""
        return self.window.newest(limit)

    def similar_readings(self, current: list[dict[str, Any]], threshold: float, exclude: list[int],
                         limit: int) -> dict[str, list]:
        """``decision_similar_readings``: one row ``{ids, names, times}``."""
        return self.readings.similar(current, threshold, exclude, limit)

    def states_after(self, points: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """``decision_states_after``: for each point the first State after it, by key (points with none are left out)."""
        rows = []
        keys = self._state_keys
        for pt in points:
            at = bisect.bisect_right(keys, (int(pt["t_ns"]), int(pt["id"])))
            if at < len(keys):
                t, sid = keys[at]
                rows.append({"key": pt["key"], "id": sid, "t_ns": t, "action_ids": self._states[sid].action_ids})
        rows.sort(key=lambda r: r["key"])
        return rows

    def paths(self, starts: list[dict[str, Any]], rel_filter: str, max_hops: int, cost_per_step: float,
              max_paths: int) -> list[dict[str, Any]]:
        """``decision_paths``: forward chain paths from the start States to Rewards, at most
        ``max_hops`` steps, best ``max_paths`` by (value desc, rank, steps, node ids).

        The rows share their lists with each other and with the memory: read them, never change them."""
        if rel_filter != f"{self.sequence_rel}>":
            return []
        chain, states, rewards = self._chain, self._states, self._rewards
        found = []
        segments = []
        for st in starts:
            key = self._chain_key.get(int(st["id"]))
            if key is None or key[1] not in states:
                continue
            at = bisect.bisect_left(chain, key)
            ids = [k[1] for k in chain[at:at + 1 + max_hops]]
            seg = len(segments)
            segments.append((st, at, ids))
            rank = int(st["rank"])
            total = 0.0
            for steps in range(1, len(ids)):
                reward = rewards.get(ids[steps])
                if reward is None:
                    continue
                total = total + reward.value  # left to right, as the query's reduce()
                found.append((total - steps * cost_per_step, rank, steps, ids[:steps + 1], seg))
        found.sort(key=lambda f: (-f[0], f[1], f[2], f[3]))
        rows = []
        lists: dict[int, list[list[int]]] = {}
        after: dict[Key, dict[str, Any]] = {}  # paths from several starts often end at the same Reward
        for value, rank, steps, node_ids, seg in found[:max_paths]:
            st, at, ids = segments[seg]
            if seg not in lists:
                lists[seg] = [states[n].action_ids if n in states else [] for n in ids[1:]]
            end_key = chain[at + steps]
            if end_key not in after:
                after[end_key] = self._next_state(end_key)
            rows.append({
                "start": int(st["id"]), "rank": rank, "steps": steps, "value": value,
                "rewards": [rewards[n].value for n in node_ids[1:] if n in rewards],
                "node_ids": node_ids, "action_lists": lists[seg][:steps], "end_t": end_key[0],
                "end_action": rewards[end_key[1]].action_id, **after[end_key],
            })
        return rows

    def _next_state(self, end_key: Key) -> dict[str, Any]:
        """The first State after a path's final Reward, its action ids and those Actions' creation times."""
        nxt = bisect.bisect_right(self._state_keys, end_key)
        if nxt >= len(self._state_keys):
            return {"next_state": None, "next_actions": [], "next_action_times": []}
        sid = self._state_keys[nxt][1]
        actions = self._states[sid].action_ids
        times = [[a, self._actions[a].t_ns] for a in sorted(set(actions)) if a in self._actions]
        return {"next_state": sid, "next_actions": actions, "next_action_times": times}

    def chain_after(self, t_ns: int, node_id: int, limit: int) -> list[dict[str, Any]]:
        """``memory_chain_after``: the chain's States and Rewards strictly after ``(t_ns, node_id)``,
        at most ``limit``, in ``(t_ns, id)`` order: ``{kind, id, t_ns, names, values, action_ids, value, source}``
        (a State has ``value``/``source`` None, a Reward empty lists)."""
        at = bisect.bisect_right(self._chain, (int(t_ns), int(node_id)))
        rows = []
        for t, nid in self._chain[at:at + max(0, int(limit))]:
            state = self._states.get(nid)
            if state is not None:
                rows.append({"kind": "State", "id": nid, "t_ns": t, "names": list(state.names),
                             "values": list(state.values), "action_ids": list(state.action_ids),
                             "value": None, "source": None})
            else:
                reward = self._rewards[nid]
                rows.append({"kind": "Reward", "id": nid, "t_ns": t, "names": [], "values": [], "action_ids": [],
                             "value": reward.value, "source": reward.source})
        return rows

    def state_values(self, ids: list[int]) -> list[dict[str, Any]]:
        """``decision_state_values``: ``{id, names, values}`` of the given States, by id."""
        rows = [{"id": i, "names": list(s.names), "values": list(s.values)}
                for i in map(int, ids) if (s := self._states.get(i)) is not None]
        return sorted(rows, key=lambda r: r["id"])

    def actions(self, ids: list[int]) -> list[dict[str, Any]]:
        """``decision_actions``: ``{id, calls, cost, direction, t_ns}`` of the given Actions, by id."""
        rows = [{"id": i, "calls": a.calls, "cost": a.cost, "direction": a.direction, "t_ns": a.t_ns}
                for i in map(int, ids) if (a := self._actions.get(i)) is not None]
        return sorted(rows, key=lambda r: r["id"])

    def action_count(self, direction: str | None = None) -> int:
        """``engine_action_count``: Actions in memory (of ``direction`` when given)."""
        return len(self._action_order.get(direction, ()))

    def action_at(self, offset: int, direction: str | None = None) -> dict[str, Any] | None:
        """``engine_action_at``: ``{id, calls}`` of the Action at ``offset`` in id order, or None."""
        order = self._action_order.get(direction, [])
        if not 0 <= offset < len(order):
            return None
        aid = order[offset]
        return {"id": aid, "calls": self._actions[aid].calls}

    def perception_names(self) -> int:
        """``engine_distinct_perception_names``: distinct perception names perceived."""
        return self.readings.names

    def sizes(self) -> dict[str, int]:
        """Nodes held per label (for benchmarks and tests)."""
        return {"Action": len(self._actions), "Perception": len(self.readings), "State": len(self._states),
                "Reward": len(self._rewards)}


def _insert(keys: list, key: Any) -> None:
    """Insert into an ascending list; appending when it is the largest (the usual case)."""
    if not keys or key > keys[-1]:
        keys.append(key)
    else:
        bisect.insort(keys, key)
