"""The graph projector: events → the thesis's episode graph in Neo4j (CONTRACTS "Graph").

One code path serves both modes: offline, ``mhbp project`` feeds a whole log; live, the recorder
feeds each written event and calls :meth:`GraphProjector.flush` before any engine reads the graph.
Each flush is one managed write transaction (``session.execute_write``, so transient errors are
retried) holding one parameterised statement (``project_batch_*``: ``UNWIND`` subqueries for the
batch's nodes, links and chain appends; a rare out-of-order chain insert takes a few more) and the
tracking position
``(:Projection {run, name: 'graph'})``; a projector killed anywhere resumes without gaps or
duplicates, and every write is a ``MERGE`` on ``(run, id)``, so replaying an event is harmless too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import neo4j
from recorders.events import (
    Event,
    FeedbackGiven,
    MacroActionCreated,
    PerceptionRecorded,
    RunStarted,
    StateCreated,
)

from mhbp import cypher
from mhbp.errors import GraphError, LogError
from projections.rows import action_row, perception_row, reward_row, state_row
from projections.chain import ChainPlan, Key, plan_chain
from projections.base import NODE_KINDS, canonical_json, check_header, graph_options, parameters
from projections.fingerprint import graph_drop, graph_fingerprint, graph_stats
from projections.guard import guarded


DEFAULT_BATCH_SIZE = 2000
"""Events per transaction: a few MB of parameters, far inside the server's transaction memory."""

_CHAIN_FILES = {
    "SEQUENCE": ("project_chain_sequence", "project_chain_insert_sequence"),
    "SpecificSEQUENCE": ("project_chain_specific", "project_chain_insert_specific"),
}
_BATCH_FILES = {"SEQUENCE": "project_batch_sequence", "SpecificSEQUENCE": "project_batch_specific"}
_NODE_FILES = (
    ("actions", "project_actions"),
    ("perceptions", "project_perceptions"),
    ("states", "project_states"),
    ("rewards", "project_rewards"),
)
_schema_done: set[tuple[int, str]] = set()


def schema_statements() -> list[str]:
    """The statements of ``schema_graph.cypher`` (constraints and indexes, each ``IF NOT EXISTS``)."""
    texts = ("\n".join(line for line in s.splitlines() if not line.lstrip().startswith("//"))
             for s in cypher.load("schema_graph").split(";\n"))
    return [t for t in texts if t.strip()]


def ensure_schema(driver: neo4j.Driver, database: str) -> None:
    """Create the graph's constraints and indexes if missing (idempotent, once per driver)."""
    key = (id(driver), database)
    if key in _schema_done:
        return
    for text in schema_statements():
        guarded(lambda t=text: driver.execute_query(t, database_=database), "creating the graph schema")
    _schema_done.add(key)


@dataclass
class _RunState:
    run_id: str
    sequence_rel: str
    created_rel: bool
    generic_sequence: bool
    applied: int = -1
    """Last index written to the graph (with the position)."""
    seen: int = -1
    """Last index taken into the buffer."""
    chain_tail: Key | None = None
    generic_tail: Key | None = None
    header: dict[str, Any] | None = None
    rows: dict[str, list[dict[str, Any]]] = field(default_factory=lambda: {k: [] for k, _ in _NODE_FILES})
    buffered: int = 0


class GraphProjector:
    """Projects events into Neo4j; see the module docstring. Implements ``Projector`` and ``Readback``."""

    handles = frozenset(
        {RunStarted.KIND, MacroActionCreated.KIND, PerceptionRecorded.KIND, FeedbackGiven.KIND, StateCreated.KIND}
    )
    atomic_position = True
    """Data and position are written in one transaction: the graph holds exactly events 0..position."""

    def __init__(self, driver: neo4j.Driver, database: str = "neo4j", batch_size: int = DEFAULT_BATCH_SIZE) -> None:
        if batch_size < 1:
            raise GraphError(f"batch_size must be at least 1, got {batch_size}")
        self.driver = driver
        self.database = database
        self.batch_size = batch_size
        self._run: _RunState | None = None
        self.transactions = 0
        ensure_schema(driver, database)

    # ------------------------------------------------------------------ Projector protocol

    def process_event(self, index: int, event: Event) -> None:
        """Buffer one event; events at or below the stored position are skipped."""
        if isinstance(event, RunStarted):
            self._start_run(index, event)
        run = self._run
        if run is None:
            raise LogError(f"event {index} ({event.KIND}) came before the run header")
        if index <= run.seen:
            return
        run.seen = index
        if isinstance(event, RunStarted):
            run.header = {
                "experiment": event.experiment,
                "seed": event.seed,
                "body_name": event.body_name,
                "body_sha256": event.body_sha256,
                "config": canonical_json(event.config),
                "parameters": parameters(event.config),
            }
        elif isinstance(event, MacroActionCreated):
            run.rows["actions"].append(action_row(event))
        elif isinstance(event, PerceptionRecorded):
            run.rows["perceptions"].append(perception_row(event))
        elif isinstance(event, StateCreated):
            run.rows["states"].append(state_row(event))
        elif isinstance(event, FeedbackGiven):
            run.rows["rewards"].append(reward_row(event))
        else:
            return
        run.buffered += 1
        if run.buffered >= self.batch_size:
            self.flush()

    def flush(self) -> None:
        """Write the buffer and the position in one transaction; nothing to do if nothing is new."""
        run = self._run
        if run is None or run.seen == run.applied:
            return
        chain_keys = [(r["t_ns"], r["id"]) for kind in ("states", "rewards") for r in run.rows[kind]]
        chain = plan_chain(run.chain_tail, chain_keys)
        generic = plan_chain(run.generic_tail, chain_keys + [(r["t_ns"], r["id"]) for r in run.rows["actions"]])
        work = _Batch(run, chain, generic)
        where = f"projecting run {run.run_id!r} up to event {run.seen}"
        with self.driver.session(database=self.database) as session:
            guarded(lambda: session.execute_write(work), where, self._stored(run.run_id))
        self.transactions += 1
        run.applied = run.seen
        run.chain_tail = chain.tail
        if run.generic_sequence:
            run.generic_tail = generic.tail
        run.header = None
        run.rows = {k: [] for k, _ in _NODE_FILES}
        run.buffered = 0

    def position(self, run_id: str) -> int | None:
        """Last applied event index of ``run_id`` (from the graph), None if never projected."""
        stored = self._load(run_id)
        return None if stored is None else stored["position"]

    # ------------------------------------------------------------------ Readback

    def counts(self, run_id: str) -> dict[str, int]:
        """Nodes per event kind that creates them (``perception_recorded`` → Perception nodes)."""
        labels, _ = graph_stats(self.driver, self.database, run_id)
        return {kind: labels.get(label, 0) for kind, label in NODE_KINDS.items()}

    def fingerprint(self, run_id: str) -> str:
        return graph_fingerprint(self.driver, self.database, run_id)

    def drop(self, run_id: str) -> int:
        if self._run is not None and self._run.run_id == run_id:
            self._run = None
        return graph_drop(self.driver, self.database, run_id)

    # ------------------------------------------------------------------ internals

    def _start_run(self, index: int, header: RunStarted) -> None:
        if self._run is not None and self._run.run_id == header.run_id:
            return
        self.flush()
        where = f"run header of {header.run_id!r} (event {index})"
        check_header(header, where)
        rel, created, generic = graph_options(header.config, where)
        run = _RunState(header.run_id, rel, created, generic)
        stored = self._load(header.run_id)
        if stored is not None:
            run.applied = run.seen = stored["position"]
            run.chain_tail = _key(stored["chain_tail"])
            run.generic_tail = _key(stored["generic_tail"])
        self._run = run

    def _load(self, run_id: str) -> dict[str, Any] | None:
        def read() -> list[dict[str, Any]]:
            # notifications off: before the first projection the property keys do not exist yet
            with self.driver.session(database=self.database, notifications_min_severity="OFF") as session:
                return session.execute_read(
                    lambda tx: [r.data() for r in tx.run(cypher.load("graph_position"), {"run": run_id})]
                )

        records = guarded(read, f"reading the projection position of run {run_id!r}")
        return records[0] if records else None

    def _stored(self, run_id: str) -> str:
        run = self._run
        if run is None:
            return ""
        return f"; the graph holds run {run_id!r} up to event {run.applied}"


class _Batch:
    """The transaction function of one flush: pure writes from prepared parameters (retry-safe)."""

    def __init__(self, run: _RunState, chain: ChainPlan, generic: ChainPlan) -> None:
        self.run, self.chain, self.generic = run, chain, generic

    def __call__(self, tx: neo4j.ManagedTransaction) -> None:
        if self.chain.inserts or (self.run.generic_sequence and self.generic.inserts):
            self._statements(tx)  # rare: an event logged after a later chain node; inserts go first
        else:
            self._one_statement(tx)

    def _one_statement(self, tx: neo4j.ManagedTransaction) -> None:
        """The usual flush: everything in one parameterised statement (one round trip)."""
        run = self.run
        rows = run.rows
        created = run.created_rel
        generic = run.generic_sequence
        tx.run(
            cypher.load(_BATCH_FILES[run.sequence_rel]),
            {
                "run": run.run_id,
                "header": [run.header] if run.header is not None else [],
                "actions": rows["actions"],
                "perceptions": rows["perceptions"],
                "states": rows["states"],
                "rewards": rows["rewards"],
                "created_pids": [r["id"] for r in rows["perceptions"] if r["action_id"] is not None] if created else [],
                "created_aids": [r["id"] for r in rows["actions"]] if created else [],
                "pairs": self.chain.pairs,
                "generic_pairs": self.generic.pairs if generic else [],
                "position": run.seen,
                "chain_tail": _list(self.chain.tail),
                "generic_tail": _list(self.generic.tail if generic else None),
            },
        ).consume()

    def _statements(self, tx: neo4j.ManagedTransaction) -> None:
        run, p = self.run, {"run": self.run.run_id}
        if run.header is not None:
            tx.run(cypher.load("project_run"), {**p, **run.header}).consume()
        for kind, name in _NODE_FILES:
            if run.rows[kind]:
                tx.run(cypher.load(name), {**p, "rows": run.rows[kind]}).consume()
        if run.created_rel:
            pids = [r["id"] for r in run.rows["perceptions"] if r["action_id"] is not None]
            aids = [r["id"] for r in run.rows["actions"]]
            if pids:
                tx.run(cypher.load("project_created_from_perceptions"), {**p, "ids": pids}).consume()
            if aids:
                tx.run(cypher.load("project_created_from_actions"), {**p, "ids": aids}).consume()
        append, insert = _CHAIN_FILES[run.sequence_rel]
        _chain(tx, p, self.chain, run.chain_tail, append, insert)
        if run.generic_sequence:
            _chain(tx, p, self.generic, run.generic_tail, "project_generic", "project_generic_insert")
            generic_tail = self.generic.tail
        else:
            generic_tail = None
        tx.run(
            cypher.load("project_position"),
            {**p, "position": run.seen, "chain_tail": _list(self.chain.tail), "generic_tail": _list(generic_tail)},
        ).consume()


def _chain(tx: neo4j.ManagedTransaction, p: dict[str, Any], plan: ChainPlan, old_tail: Key | None,
           append: str, insert: str) -> None:
    for node_id in plan.inserts:
        tx.run(cypher.load(insert), {**p, "id": node_id, "tail": old_tail[1] if old_tail else None}).consume()
    if plan.pairs:
        tx.run(cypher.load(append), {**p, "pairs": plan.pairs}).consume()


def _key(value: Any) -> Key | None:
    return None if value is None else (int(value[0]), int(value[1]))


def _list(key: Key | None) -> list[int] | None:
    return None if key is None else [key[0], key[1]]
