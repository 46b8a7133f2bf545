"""``LogWriter.durable`` is exactly what a kill keeps (the live graph applies only durable events):
after every event, when any one of the writer's system calls fails with ``ENOSPC`` (injected in
``recorders.files``, the half-written bytes of a filling disk included), and when the kernel itself
refuses a write past a file-size limit (``RLIMIT_FSIZE``, in a child process)."""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from mhbp.errors import LogError
from recorders.events import Event, RunEnded
from recorders.reader import open_log
from recorders.writer import LogWriter, journal_path
from tests.factories.samples import sample_header, sample_run
from tests.recorders.io_faults import Faults

SETTINGS = {"flush_seconds": 0.5, "chunk_size": 2048}
ROOT = Path(__file__).resolve().parents[2]


def _events() -> list[Event]:
    body = list(sample_run(5.0, np.random.default_rng(8)))
    return [sample_header(seed=8), *body, RunEnded(body[-1].t_ns, "completed")]


def _kept(path: Path, where: Path) -> list[Event]:
    """The events a reader gets from the files as they are on disk now (copied, as a kill leaves them)."""
    where.mkdir(exist_ok=True)
    copy = where / path.name
    shutil.copy(path, copy)
    if journal_path(path).exists():
        shutil.copy(journal_path(path), journal_path(copy))
    else:
        journal_path(copy).unlink(missing_ok=True)
    return list(open_log(copy).events())


def test_durable_is_what_a_kill_keeps_after_every_event(tmp_path: Path) -> None:
    events = _events()
    path = tmp_path / "live.mcap"
    writer = LogWriter(path, events[0], **SETTINGS)
    durable = []
    for n, event in enumerate(events[1:-1], start=1):
        writer.write(event)
        if n % 7 == 0:
            writer.sync()
        kept = _kept(path, tmp_path / "snapshot")
        assert len(kept) == writer.durable and kept == events[: len(kept)], n
        durable.append(writer.durable)
    writer.close(events[-1])
    assert len(set(durable)) > 10, "durable moved with the syncs and the chunk closes"
    assert len(open_log(path)._layout.chunks) > 3


def _record(path: Path, events: list[Event]) -> LogWriter:
    writer = LogWriter(path, events[0], **SETTINGS)
    for n, event in enumerate(events[1:-1], start=1):
        writer.write(event)
        if n % 9 == 0:
            writer.sync()
    writer.close(events[-1])
    return writer


def test_a_full_disk_at_any_call_leaves_exactly_the_durable_events(tmp_path: Path, monkeypatch) -> None:
    events = _events()
    faults = Faults(monkeypatch)
    faults.arm(None)
    _record(tmp_path / "probe.mcap", events)
    calls = list(faults.calls)
    assert {"create", "write", "rewind", "fsync"} <= set(calls) and calls.count("write") > 20
    for at in range(len(calls)):
        path = tmp_path / f"at-{at}.mcap"
        faults.arm(at)
        writer = None
        try:
            writer = LogWriter(path, events[0], **SETTINGS)
            for n, event in enumerate(events[1:-1], start=1):
                writer.write(event)
                if n % 9 == 0:
                    writer.sync()
            writer.close(events[-1])
        except (OSError, LogError) as exc:
            failed = exc
        else:
            pytest.fail(f"call {at} ({calls[at]}) failed and nothing said so")
        faults.arm(None)
        if writer is None:  # the log could not be started: nothing is left
            assert not path.exists() and not journal_path(path).exists(), at
            continue
        assert isinstance(failed, OSError) and failed.errno == errno.ENOSPC, (at, failed)
        durable = writer.durable
        kept = list(open_log(path).events())
        assert len(kept) == durable and kept == events[:durable], (at, calls[at], len(kept), durable)
        if calls[at] == "fsync":  # every byte was handed over: the log is complete
            assert open_log(path).status().complete and durable == len(events)
        with pytest.raises(LogError, match="takes no more after a failed write"):
            writer.sync()
        writer.close()  # the failure was raised where it happened
        writer.abandon()
        assert list(open_log(path).events()) == kept, "closing after the failure changed nothing"


CHILD = textwrap.dedent(
    """
    import json, os, resource, signal, sys
    from pathlib import Path
    import numpy as np
    from tests.factories.samples import sample_header, sample_run
    from recorders.writer import LogWriter

    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG instead
    folder, chunk_size = Path(sys.argv[1]), int(sys.argv[2])
    events = list(sample_run(40.0, np.random.default_rng(3)))
    for limit in map(int, sys.argv[3:]):
        pid = os.fork()
        if pid == 0:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))
            writer = LogWriter(folder / f"{limit}.mcap", sample_header(seed=3), flush_seconds=1.0, chunk_size=chunk_size)
            error = None
            try:
                for event in events:
                    writer.write(event)
                writer.close()
            except OSError as exc:
                error = exc.errno
            print(json.dumps({"limit": limit, "durable": writer.durable, "count": writer.count, "errno": error}), flush=True)
            os._exit(0)  # as a kill: nothing closed, nothing cleaned up
        os.waitpid(pid, 0)
    """
)


@pytest.mark.parametrize("chunk_size", [2048, 1024 * 1024], ids=["small-chunks", "journal-fills"])
def test_durable_is_what_reads_back_when_the_kernel_refuses_a_write(tmp_path: Path, chunk_size: int) -> None:
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    limits = list(range(4000, 30000, 1187))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    done = subprocess.run([sys.executable, str(script), str(tmp_path), str(chunk_size), *map(str, limits)],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    results = [json.loads(line) for line in done.stdout.splitlines()]
    assert [r["limit"] for r in results] == limits
    for result in results:
        assert result["errno"] == errno.EFBIG, result  # every limit stopped the run somewhere
        path = tmp_path / f"{result['limit']}.mcap"
        assert open_log(path).status().count == result["durable"], result
    assert len({r["durable"] for r in results}) > 5
