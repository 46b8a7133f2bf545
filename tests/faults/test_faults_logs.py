"""Bad logs given to the real ``mhbp`` entry point: every reading command refuses a damaged,
foreign or newer log with one ``error:`` line naming the file and the place, exits non-zero,
prints nothing on stdout and writes no file; a truncated log is read up to its last whole event
and said to be truncated. Also ``mhbp log recover`` refusing to overwrite.

Neo4j is pointed at a dead port (see ``tests/harness.py``), so no command here can reach it.
"""

from __future__ import annotations

import re
import uuid
from pathlib import Path

import pytest

from recorders.reader import open_log
from tests.faults import fault_logs as fl
from tests.harness import run


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("fault-logs")
    run = f"test-fault-{uuid.uuid4().hex[:10]}"
    good = fl.sample_log(d / "good.mcap", run)
    header, events = fl.sample_events(run)
    made = {
        "good": good,
        "truncated": fl.truncated(good, d / "truncated.mcap"),
        "bad_magic": fl.bad_magic(good, d / "bad_magic.mcap"),
        "garbage": fl.garbage(d / "garbage.mcap"),
        "chunk_crc": fl.bad_chunk_crc(good, d / "chunk_crc.mcap"),
        "payload": fl.bad_payload(good, d / "payload.mcap"),
        "newer": fl.newer_version(d / "newer.mcap", header, events),
        "kind": fl.unknown_kind(d / "kind.mcap", header, events),
        "empty": fl.empty(d / "empty.mcap"),
        "missing": d / "missing.mcap",
        "directory": d / "a-folder.mcap",
    }
    made["directory"].mkdir()
    return made


def _second_chunk(logs: dict[str, Path]) -> int:
    return fl.chunk_offsets(logs["good"])[1]


# What the error line must say for each fault (besides the file's path).
EXPECTED = {
    "bad_magic": r"byte 0: bad magic, this is not an MCAP file",
    "garbage": r"byte 0: bad magic, this is not an MCAP file",
    "chunk_crc": r"byte {chunk}: bad CRC in chunk",
    "payload": r"byte {chunk}: (chunk does not decompress|bad CRC in chunk)",
    "newer": r"event \d+: joint_states event has schema version 99, newer than this mHBP understands \(2\)",
    "kind": r"event \d+: unknown event kind 'tutor_gesture'",
    "empty": r"byte 0: the file ends inside the MCAP magic",
    "missing": r"no (such log file|log file at)",
    "directory": r"(not a regular file|no log file at|not a folder of Parquet tables)",
}

READERS = {
    "log info": ("log", "info"),
    "log cat": ("log", "cat"),
    "decisions": ("decisions",),
    "project": ("project", "--no-neo4j", "--no-progress", "--tables", "{out}"),
    "report": ("report", "-o", "{out}", "{log}"),
    "replay": ("replay", "-q"),
}

# `log cat` (the reference reader) meets every fault; the other commands a representative set
# (they share the reader, but each has its own way in: its own existence check, a tables folder,
# a staging folder, a preflight).
CASES = [("log cat", fault) for fault in EXPECTED] + [
    (command, fault)
    for command in ("log info", "decisions", "project", "report", "replay")
    for fault in ("garbage", "chunk_crc", "newer", "missing", "directory")
    if (command, fault) != ("replay", "newer")  # needs a log of a real body: tests/faults/test_faults_graph.py
]


def _argv(command: str, log: Path, out: Path) -> list[str]:
    args = [a.format(out=out, log=log) for a in READERS[command]]
    return args if "{log}" in READERS[command] else [*args, str(log)]


@pytest.mark.parametrize(("command", "fault"), CASES, ids=[f"{c}-{f}".replace(" ", "_") for c, f in CASES])
def test_a_bad_log_is_one_line_nonzero_and_no_output(logs: dict[str, Path], tmp_path: Path,
                                                     command: str, fault: str) -> None:
    log = logs[fault]
    out = tmp_path / "out"
    before = sorted(p.name for p in log.parent.iterdir())
    result = run(*_argv(command, log, out))
    line = result.one_error_line()
    assert str(log) in line, f"the error names the file: {line}"
    assert re.search(EXPECTED[fault].format(chunk=_second_chunk(logs)), line), line
    assert not out.exists(), "no tables folder / report folder is created for a refused log"
    assert sorted(p.name for p in log.parent.iterdir()) == before, "nothing written next to the log"
    if command == "log info" and fault in ("newer", "kind"):
        assert "status:      complete" in result.out, "info still summarises a log it cannot decode"
    else:
        assert result.out == "", "nothing printed before the refusal"


def test_the_damage_offset_is_a_chunk_of_the_log(logs: dict[str, Path]) -> None:
    """The byte offset the CRC error names is where the damaged chunk starts (checked independently)."""
    assert _second_chunk(logs) in open_log(logs["good"])._layout.chunks
    data, damaged = logs["good"].read_bytes(), logs["chunk_crc"].read_bytes()
    diff = [i for i in range(len(data)) if data[i] != damaged[i]]
    assert diff == [_second_chunk(logs) + fl.CHUNK_CRC_OFFSET]


def test_a_truncated_log_is_read_and_said_to_be_truncated(logs: dict[str, Path], tmp_path: Path) -> None:
    log = logs["truncated"]
    kept = open_log(log).status().count
    assert 0 < kept < open_log(logs["good"]).status().count

    info = run("log", "info", log)
    assert info.code == 0 and info.err == "", info.err
    assert f"truncated after event {kept - 1}" in info.out

    cat = run("log", "cat", log)
    assert cat.code == 0 and len(cat.out.splitlines()) == kept
    assert cat.err_lines == [line for line in cat.err_lines if line.startswith("note: ")] and len(cat.err_lines) == 1
    assert f"truncated after event {kept - 1}" in cat.err

    decisions = run("decisions", log)
    assert decisions.code == 0 and "truncated after event" in decisions.err and "Traceback" not in decisions.err

    tables = tmp_path / "tables"
    project = run("project", "--no-neo4j", "--no-progress", "--tables", tables, log)
    assert project.code == 0, project.err
    assert "truncated" in project.out and f"projecting up to its last whole event ({kept - 1})" in project.out
    assert (tables / "runs").is_dir()

    report = run("report", "-o", tmp_path / "report", log)
    assert report.code == 0, report.err
    assert f"truncated after event {kept - 1}" in report.err and report.err.startswith("warning: ")
    assert f"the log is truncated after event {kept - 1}" in (tmp_path / "report" / "report.md").read_text()


def test_project_into_existing_tables_keeps_them_on_a_bad_log(logs: dict[str, Path], tmp_path: Path) -> None:
    tables = tmp_path / "tables"
    assert run("project", "--no-neo4j", "--no-progress", "--tables", tables, logs["good"]).code == 0
    files = {p: p.read_bytes() for p in sorted(tables.rglob("*")) if p.is_file()}
    assert files
    for fault in ("newer", "kind", "chunk_crc"):
        run("project", "--no-neo4j", "--no-progress", "--tables", tables, logs[fault]).one_error_line()
    assert {p: p.read_bytes() for p in sorted(tables.rglob("*")) if p.is_file()} == files


def test_report_over_an_existing_report_keeps_it_on_a_bad_log(logs: dict[str, Path], tmp_path: Path) -> None:
    out = tmp_path / "report"
    out.mkdir()
    (out / "report.md").write_text("the previous report\n")
    line = run("report", "-o", out, logs["good"], logs["newer"]).one_error_line()
    assert str(logs["newer"]) in line
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]
    assert (out / "report.md").read_text() == "the previous report\n"


def test_recover_never_overwrites(logs: dict[str, Path], tmp_path: Path) -> None:
    source = tmp_path / "cut.mcap"
    source.write_bytes(logs["truncated"].read_bytes())
    original = source.read_bytes()
    existing = tmp_path / "existing.mcap"
    existing.write_bytes(b"someone's file")

    line = run("log", "recover", source, existing).one_error_line()
    assert str(existing) in line and "--force" in line
    assert existing.read_bytes() == b"someone's file"

    line = run("log", "recover", source, source).one_error_line()
    assert "overwrite the input" in line
    line = run("log", "recover", source, tmp_path / "." / "cut.mcap").one_error_line()
    assert "overwrite the input" in line, "the same file by another spelling"
    assert source.read_bytes() == original

    line = run("log", "recover", source, tmp_path, "--force").one_error_line()
    assert "not a regular file" in line
    line = run("log", "recover", source, tmp_path / "no-such-folder" / "x.mcap").one_error_line()
    assert "does not exist" in line
    line = run("log", "recover", logs["garbage"], tmp_path / "from-garbage.mcap").one_error_line()
    assert "bad magic" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.mcap", "existing.mcap"], "no temporary file left"

    ok = run("log", "recover", source, existing, "--force")
    assert ok.code == 0, ok.err
    assert open_log(existing).status().complete
    assert open_log(existing).status().count == open_log(source).status().count


def test_an_output_path_that_is_a_file_or_unwritable(logs: dict[str, Path], tmp_path: Path) -> None:
    a_file = tmp_path / "notes.txt"
    a_file.write_text("keep me\n")
    for args, needle in [
        (["report", "-o", a_file, logs["good"]], f"-o {a_file}: {a_file} is a file, not a folder"),
        (["report", "-o", a_file / "sub", logs["good"]], f"{a_file} is a file, not a folder"),
        (["project", "--no-neo4j", "--no-progress", "--tables", a_file, logs["good"]], f"--tables {a_file}: {a_file} is a file"),
        (["log", "recover", logs["truncated"], "/proc/recovered.mcap"], "/proc: cannot write the output there"),
    ]:
        result = run(*args)
        assert needle in result.one_error_line()
        assert result.out == ""
    assert a_file.read_text() == "keep me\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]
