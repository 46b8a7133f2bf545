"""Event-log throughput: events/s written and read back, and the recording overhead as a ratio.

    .venv/bin/python bench/log_throughput.py [--seconds 2000] [--repeats 5] [--json]

One seeded babbling-like run (``tests.factories.samples.sample_run``: macro-action, micro-action,
perception, pain reward, state, decision, joint states every other cycle) of ``--seconds``
simulated seconds is generated in three ways, interleaved ``--repeats`` times in one process
so machine load hits all of them alike:

* ``generate only``: the event generation loop, events dropped (writing nothing);
* ``generate + JSON encode``: the same loop, each event only encoded (the JSON share of writing);
* ``generate + write``: the same loop, every event handed to ``LogWriter.write`` (1 s flush);
* ``read back``: ``read_events`` of that file (typed events), and ``LogReader.raw`` (bytes only).

The medians are printed side by side; the overhead ratio is (generate + write) / (generate only).

The writer against the plain mcap writer, on the same events held in memory (generation left out):

* ``LogWriter``: ``LogWriter.write`` of every event (encoding, checks, chunking by simulated time);
* ``plain mcap``: ``mcap.writer.Writer`` with its defaults (1 MiB zstd chunks) adding the very same
  payload bytes (encoded beforehand) on one channel per kind;

``write_ratio_to_plain_mcap`` = plain mcap wall ÷ LogWriter wall (1.0 = as fast; target ≥ 0.8), and
the same ratio with the JSON encoding the writer does (msgspec's, measured alone: the bounds checks
stay in) taken out of the LogWriter's. The machine's load average is printed beside the figures.
Files go to a temporary folder, removed at the end.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import msgspec
import numpy as np

from recorders.events import RunEnded, encode
from recorders.reader import open_log, read_events
from recorders.writer import LogWriter
from tests.factories.samples import sample_header, sample_run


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


def _log_writer(events: list, path: Path) -> int:
    with LogWriter(path, sample_header(seed=1)) as writer:
        for event in events:
            writer.write(event)
        return writer.count


def _encode_all(events: list) -> int:
    """The JSON encoding alone, as the writer does it (msgspec, keys sorted; the writer's bounds checks
    are not in it)."""
    encoder = msgspec.json.Encoder(order="sorted")
    for event in events:
        encoder.encode(event)
    return len(events)


def _plain_mcap(payloads: list, path: Path) -> int:
    from mcap.writer import Writer

    from recorders.events import EVENT_TYPES
    from recorders.schema import schema_bytes

    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="plain", library="bench")
        channels = {}
        for kind, cls in sorted(EVENT_TYPES.items()):
            schema = writer.register_schema(kind, "jsonschema", schema_bytes(cls))
            channels[kind] = writer.register_channel(cls.TOPIC, "json", schema)
        for index, (kind, t_ns, data) in enumerate(payloads):
            writer.add_message(channels[kind], log_time=t_ns, data=data, publish_time=t_ns, sequence=index)
        writer.finish()
    return len(payloads)


def _timed(fn, *args) -> tuple[float, float, object]:
    """(wall seconds, CPU seconds of this process, result)."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn(*args)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2000.0, help="simulated seconds per run (default 2000)")
    parser.add_argument("--repeats", type=int, default=5, help="interleaved repetitions (default 5)")
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = parser.parse_args()

    names = ("generate", "encode", "record", "read", "raw", "logwriter", "encode_only", "plain_mcap")
    events = list(sample_run(args.seconds, np.random.default_rng(1)))
    payloads = [(e.KIND, e.t_ns, encode(e)) for e in events]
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
            "logwriter": lambda: _log_writer(events, Path(tmp) / "lw.mcap"),
            "encode_only": lambda: _encode_all(events),
            "plain_mcap": lambda: _plain_mcap(payloads, Path(tmp) / "plain.mcap"),
        }
        for _ in range(args.repeats):
            for name in names:  # interleaved: every repeat runs each step once, in this order
                w, c, counts[name] = _timed(steps[name])
                wall[name].append(w)
                cpu[name].append(c)
        size = path.stat().st_size
        plain_size = (Path(tmp) / "plain.mcap").stat().st_size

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
    ratio = mw["plain_mcap"] / mw["logwriter"]
    ratio_codec_free = mw["plain_mcap"] / max(1e-9, mw["logwriter"] - mw["encode_only"])
    print(f"same {len(events)} events in memory: LogWriter {mw['logwriter']:.3f} s ({size} B), JSON encoding alone "
          f"{mw['encode_only']:.3f} s, plain mcap writer {mw['plain_mcap']:.3f} s ({plain_size} B)")
    ratio_cpu = mc["plain_mcap"] / mc["logwriter"]
    load = os.getloadavg()
    print(f"write ratio to plain mcap: {ratio:.2f} wall, {ratio_cpu:.2f} CPU (encoding taken out: {ratio_codec_free:.2f} wall); target >= 0.8")
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} CPUs")
    if args.json:
        import json

        print(json.dumps({
            "seconds": args.seconds, "events": len(events), "repeats": args.repeats,
            "logwriter_s": round(mw["logwriter"], 4), "encode_s": round(mw["encode_only"], 4),
            "plain_mcap_s": round(mw["plain_mcap"], 4), "log_bytes": size, "plain_mcap_bytes": plain_size,
            "write_ratio_to_plain_mcap": round(ratio, 3),
            "write_ratio_to_plain_mcap_without_encoding": round(ratio_codec_free, 3),
            "write_ratio_to_plain_mcap_cpu": round(ratio_cpu, 3),
            "write_events_per_s": round(counts["record"] / mw["record"]),
            "load_average_1m": round(load[0], 2),
            "read_typed_events_per_s": round(counts["read"] / mw["read"]),
        }, sort_keys=True))


if __name__ == "__main__":
    main()
