"""Event-log throughput: events/s written and read back, and the recording overhead as a ratio.

    .venv/bin/python bench/log_throughput.py [--seconds 2000] [--repeats 5]

One seeded babbling-like run (``recorders._samples.sample_run``: macro-action, micro-action,
perception, pain reward, state, decision, joint states every other cycle) of ``--seconds``
simulated seconds is generated in three ways, interleaved ``--repeats`` times in one process
so machine load hits all of them alike:

* ``generate only``: the event generation loop, events dropped (writing nothing);
* ``generate + JSON encode``: the same loop, each event only encoded (the JSON share of writing);
* ``generate + write``: the same loop, every event handed to ``LogWriter.write`` (1 s flush);
* ``read back``: ``read_events`` of that file (typed events), and ``LogReader.raw`` (bytes only).

The medians are printed side by side; the overhead ratio is (generate + write) / (generate only).
Files go to a temporary folder, removed at the end.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from tests.factories.samples import sample_header, sample_run
from recorders.events import RunEnded, encode
from recorders.reader import open_log, read_events
from recorders.writer import LogWriter


def _generate(seconds: float) -> int:
    count = 0
    for _ in sample_run(seconds, np.random.default_rng(1)):
        count += 1
    return count


def _encode(seconds: float) -> int:
    count = 0
    for event in sample_run(seconds, np.random.default_rng(1)):
        encode(event)
        count += 1
    return count


def _record(seconds: float, path: Path) -> int:
    with LogWriter(path, sample_header(seed=1)) as writer:
        event = None
        for event in sample_run(seconds, np.random.default_rng(1)):
            writer.write(event)
        writer.close(RunEnded(event.t_ns if event else 0, "completed"))
        return writer.count


def _timed(fn, *args) -> tuple[float, float, object]:
    """(wall seconds, CPU seconds of this process, result)."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn(*args)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2000.0, help="simulated seconds per run (default 2000)")
    parser.add_argument("--repeats", type=int, default=5, help="interleaved repetitions (default 5)")
    args = parser.parse_args()

    names = ("generate", "encode", "record", "read", "raw")
    wall: dict[str, list[float]] = {k: [] for k in names}
    cpu: dict[str, list[float]] = {k: [] for k in names}
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory(prefix="mhbp-bench-log-") as tmp:
        path = Path(tmp) / "run.mcap"
        steps = {
            "generate": lambda: _generate(args.seconds),
            "encode": lambda: _encode(args.seconds),
            "record": lambda: _record(args.seconds, path),
            "read": lambda: len(read_events(path)[0]),
            "raw": lambda: sum(1 for _ in open_log(path).raw()),
        }
        for _ in range(args.repeats):
            for name in names:  # interleaved: every repeat runs each step once, in this order
                w, c, counts[name] = _timed(steps[name])
                wall[name].append(w)
                cpu[name].append(c)
        size = path.stat().st_size

    mw = {k: statistics.median(v) for k, v in wall.items()}
    mc = {k: statistics.median(v) for k, v in cpu.items()}
    written = counts["record"]
    print(f"run: {args.seconds:g} s simulated, {written} events in the log ({counts['generate']} generated), "
          f"{size} bytes ({size / written:.1f} B/event); median of {args.repeats} interleaved repeats")
    print(f"{'':<28}{'wall s':>9}{'events/s':>10}{'CPU s':>9}{'events/CPU-s':>14}")
    rows = [
        ("generate only (no writer)", "generate"),
        ("generate + JSON encode", "encode"),
        ("generate + write", "record"),
        ("read back, typed events", "read"),
        ("read back, raw bytes", "raw"),
    ]
    for label, key in rows:
        n = counts[key]
        print(f"{label:<28}{mw[key]:>9.3f}{n / mw[key]:>10.0f}{mc[key]:>9.3f}{n / mc[key]:>14.0f}")
    print(
        f"recording overhead, (generate + write) / (generate only): "
        f"{mw['record'] / mw['generate']:.2f}x wall, {mc['record'] / mc['generate']:.2f}x CPU"
    )


if __name__ == "__main__":
    main()
