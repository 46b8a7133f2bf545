"""The live graph: the recorder's events projected into Neo4j behind the log, off the critical path.

The graph follows the log, never leads it: an event is handed to the graph only once the log
writer has handed it to the OS (:attr:`recorders.writer.LogWriter.durable`: in a closed chunk or
in the journal), so a recorder killed at any instant leaves a graph that holds a prefix of what
the log holds. A background thread applies the events in batches from a bounded queue, one
:meth:`~projections.graph.GraphProjector.flush` (one statement) for whatever is queued when it
looks, so a backlog becomes one larger transaction rather than many; the recording only waits
when ``queue_batches`` batches are already waiting.

:meth:`LiveGraph.sync` is for a reader that needs the graph to hold every event written so far
(the Decision Engine's ``neo4j`` memory): it syncs the log (a byte-neutral journal append), hands
over every pending event and waits until the thread has applied them.

A failure of the thread (Neo4j gone, a refused write) is never dropped: the first error is kept,
nothing more is sent, and the next :meth:`process_event`, :meth:`sync` or :meth:`close` raises it
as one :class:`~mhbp.errors.GraphError` line, so the recorder stops at once with the log it has
(which the graph never got ahead of).
"""

from __future__ import annotations

import queue
import threading
import time
from typing import Any, Protocol

from recorders.events import Event

from mhbp.errors import GraphError, MhbpError

DEFAULT_QUEUE_BATCHES = 256
"""Batches (one per log sync: about a simulated second of events) waiting for the thread before
the recording waits for it (backpressure that bounds the memory a slow server can cost)."""


class DurableLog(Protocol):
    """What the live graph needs of the log writer."""

    @property
    def durable(self) -> int:
        """Events handed to the OS (indices ``0 .. durable - 1``)."""

    def sync(self) -> None:
        """Hand every written event to the OS."""


class LiveGraph:
    """Feeds a :class:`~projections.graph.GraphProjector` from a background thread; see the module doc."""

    def __init__(self, projector: Any, *, queue_batches: int = DEFAULT_QUEUE_BATCHES) -> None:
        if queue_batches < 1:
            raise GraphError(f"queue_batches must be at least 1, got {queue_batches}")
        self.projector = projector
        self.log: DurableLog | None = None
        self._pending: list[tuple[int, Event]] = []
        self._queue: queue.Queue[list[tuple[int, Event]] | None] = queue.Queue(maxsize=queue_batches)
        self._error: BaseException | None = None
        self._failed_at = -1
        self.applied = -1
        """Index of the last event the thread has applied (with its position) to the graph."""
        self.handed = -1
        """Index of the last event handed to the thread."""
        self.wait_seconds = 0.0
        """Wall time the recording spent waiting for the graph (full queue, syncs)."""
        self.syncs = 0
        self.batches = 0
        self._closed = False
        self._thread = threading.Thread(target=self._work, name="mhbp-live-graph", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ the recorder's side

    def attach(self, log: DurableLog) -> None:
        """Bind the log writer whose durable events may be applied (events before it only wait)."""
        self.log = log
        self._hand_over()

    def process_event(self, index: int, event: Event) -> None:
        """Take one event (already written to the log); it is applied once the log has it on disk."""
        if self._closed:
            raise GraphError(f"the live graph is closed; cannot take event {index} ({event.KIND})")
        if self._error is not None:
            self.raise_failure()
        self._pending.append((index, event))
        log = self.log
        if log is not None and log.durable > self._pending[0][0]:
            self._hand_over()

    def sync(self) -> None:
        """Return once the graph holds every event taken so far (the log synced first)."""
        start = time.perf_counter()
        if self.log is not None:
            self.log.sync()
        self._hand_over()
        self._queue.join()
        self.syncs += 1
        self.wait_seconds += time.perf_counter() - start
        self.raise_failure()

    def close(self) -> None:
        """Apply what the log holds, stop the thread and raise a failure if there was one. Idempotent."""
        if self._closed:
            self.raise_failure()
            return
        try:
            self._hand_over()
            if self._pending and self.log is not None:
                self.sync()
        finally:
            self._closed = True
            self._put(None)
            self._thread.join()
        self.raise_failure()

    @property
    def failed(self) -> bool:
        return self._error is not None

    def raise_failure(self) -> None:
        """Raise the thread's first error as one :class:`GraphError` line (nothing if it never failed)."""
        exc = self._error
        if exc is None:
            return
        what = exc.message if isinstance(exc, MhbpError) else f"{type(exc).__name__}: {exc}"
        held = f"up to event {self.applied}" if self.applied >= 0 else "no event"
        raise GraphError(
            f"the live graph stopped at event {self._failed_at}: {what}; the graph holds {held}",
            hint="the log is complete: 'mhbp project LOG' builds the graph from it",
        )

    # ------------------------------------------------------------------ internals

    def _hand_over(self) -> None:
        """Queue the pending events the log has on disk (blocks while the queue is full)."""
        log = self.log
        if log is None or not self._pending:
            return
        durable = log.durable
        pending = self._pending
        cut = len(pending)
        while cut and pending[cut - 1][0] >= durable:
            cut -= 1
        if not cut:
            return
        batch, self._pending = pending[:cut], pending[cut:]
        self.handed = batch[-1][0]
        if self._error is not None:
            return  # failed: the log keeps everything, the graph is rebuilt from it afterwards
        self._put(batch)

    def _put(self, item: list[tuple[int, Event]] | None) -> None:
        if self._queue.full():
            start = time.perf_counter()
            self._queue.put(item)
            self.wait_seconds += time.perf_counter() - start
        else:
            self._queue.put(item)

    def _work(self) -> None:
        while True:
            items = [self._queue.get()]
            while items[-1] is not None:  # coalesce a backlog into one flush (one transaction)
                try:
                    items.append(self._queue.get_nowait())
                except queue.Empty:
                    break
            try:
                batch = [pair for item in items if item is not None for pair in item]
                if batch and self._error is None:
                    self._apply(batch)
            finally:
                for _ in items:
                    self._queue.task_done()
            if items[-1] is None:
                return

    def _apply(self, batch: list[tuple[int, Event]]) -> None:
        try:
            for index, event in batch:
                self.projector.process_event(index, event)
            self.projector.flush()
        except BaseException as exc:  # noqa: BLE001 - kept and raised on the recorder's side
            self._error = exc
            self._failed_at = batch[0][0]
            return
        self.applied = batch[-1][0]
        self.batches += 1
