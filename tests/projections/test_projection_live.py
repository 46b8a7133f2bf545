"""The live graph's own logic (projections.live.LiveGraph) with an in-memory projector and log:
it applies only what the log has on disk, syncs on demand, and never drops a failure."""

from __future__ import annotations

import pytest

from mhbp.errors import GraphError
from projections.live import LiveGraph
from recorders.events import PerceptionRecorded


class FakeLog:
    def __init__(self) -> None:
        self.count = 0
        self.durable = 0

    def write(self) -> int:
        self.count += 1
        return self.count - 1

    def sync(self) -> None:
        self.durable = self.count


class FakeProjector:
    def __init__(self, fail_at: int | None = None) -> None:
        self.applied: list[int] = []
        self.buffer: list[int] = []
        self.fail_at = fail_at

    def process_event(self, index: int, event: object) -> None:
        if index == self.fail_at:
            raise GraphError("Neo4j refused the write")
        self.buffer.append(index)

    def flush(self) -> None:
        self.applied += self.buffer
        self.buffer = []


def _event(i: int) -> PerceptionRecorded:
    return PerceptionRecorded(t_ns=i, perception_id=i + 1, name="RArmEly", value=0.0)


def test_only_events_the_log_has_on_disk_reach_the_graph() -> None:
    log, projector = FakeLog(), FakeProjector()
    live = LiveGraph(projector)
    live.attach(log)
    for _ in range(10):
        live.process_event(log.write(), _event(log.count))
    live._queue.join()  # let the thread finish whatever it was given
    assert projector.applied == []  # nothing durable yet: the graph waits for the log
    log.durable = 4
    live.process_event(log.write(), _event(log.count))
    live._queue.join()
    assert projector.applied == [0, 1, 2, 3]
    live.sync()  # syncs the log, then waits for the rest
    assert projector.applied == list(range(11)) and log.durable == 11
    live.close()


def test_a_failure_is_raised_at_sync_and_close_and_later_events_are_not_sent() -> None:
    log, projector = FakeLog(), FakeProjector(fail_at=3)
    live = LiveGraph(projector)
    live.attach(log)
    for _ in range(6):
        live.process_event(log.write(), _event(log.count))
    with pytest.raises(GraphError, match="the live graph stopped at event 0: Neo4j refused the write") as caught:
        live.sync()
    assert "mhbp project LOG" in caught.value.hint
    with pytest.raises(GraphError, match="stopped at event 0"):
        live.process_event(log.write(), _event(log.count))  # the next event says so too: the recorder stops
    with pytest.raises(GraphError):
        live.close()
    assert projector.applied == []


def test_a_full_queue_makes_the_recording_wait_instead_of_growing() -> None:
    log, projector = FakeLog(), FakeProjector()
    live = LiveGraph(projector, queue_batches=1)
    live.attach(log)
    for _ in range(50):
        live.process_event(log.write(), _event(log.count))
        log.sync()
    live.close()
    assert projector.applied == list(range(50))
    with pytest.raises(GraphError, match="closed"):
        live.process_event(50, _event(50))
