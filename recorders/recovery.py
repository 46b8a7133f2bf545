"""Rewrite a truncated log (crashed writer) as a complete one, keeping every readable event.

The input is read as usual or, when it is damaged, in salvage mode (a linear scan that
stops at the first damaged record); its side journal counts only if it is bound to it and intact
(:mod:`recorders._journal`), else the events are those of its own chunks and the status says why.
Every event is written again with the same writer settings (``flush_seconds`` and ``chunk_size``
from the input's ``mhbp.writer`` metadata) into a temporary file next to the output, with no
journal of its own, and renamed into place only when it is complete: there is never a partial
output file, and a failure (a full disk) is one :class:`~mhbp.errors.LogError` line that leaves
no temporary file and any earlier output as it was. No ``RunEnded`` is invented; the output
carries an ``mhbp.recovery`` metadata record that says what the input was.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from mhbp.errors import LogCorruptError, LogError
from recorders import _format as fmt
from recorders import files
from recorders.reader import LogReader, LogStatus, open_log
from recorders.writer import LogWriter


def recover(source: Path, target: Path, *, force: bool = False) -> tuple[LogStatus, LogStatus]:
    """Rewrite ``source`` into ``target``; returns ``(status of source, status of target)``.

    Refuses to write over ``source`` (always) or over an existing ``target`` (unless ``force``).
    """
    source, target = Path(source), Path(target)
    if target.exists() and source.exists() and os.path.samefile(source, target):
        raise LogError(f"{target}: the output would overwrite the input log; choose another OUT path")
    if target.exists() and not target.is_file():
        raise LogError(f"{target}: the output path exists and is not a regular file", hint="give a file name for OUT")
    if target.exists() and not force:
        raise LogError(f"{target}: the output file exists; pass --force to replace it")
    if not target.parent.is_dir():
        raise LogError(f"{target.parent}: the output directory does not exist")
    try:
        reader = open_log(source)
    except LogCorruptError:
        reader = open_log(source, scan=True)  # a damaged summary: keep the chunks before it
    before = reader.status()
    flush_seconds = _flush_seconds(reader)
    note = {
        "source": source.name,
        "source_status": before.message,
        "events": str(before.count),
    }
    existed = target.exists()
    try:
        handle, temp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent)
    except OSError as exc:
        raise LogError(f"{target.parent}: cannot write the output there ({exc.strerror or exc})") from None
    os.close(handle)
    temp = Path(temp_name)
    writer = None
    try:
        events = reader.events()
        writer = LogWriter(temp, reader.header, flush_seconds=flush_seconds, chunk_size=_chunk_size(reader),
                           metadata={fmt.RECOVERY_METADATA: note}, journal=False)
        next(events)  # the header, already written by LogWriter
        for event in events:
            writer.write(event)
        writer.close()
        files.replace(temp, target)
    except OSError as exc:  # a full disk, most likely: nothing is left behind, an older TARGET stays
        kept = f"; {target} is unchanged" if existed else ""
        raise LogError(
            f"{target}: cannot write the recovered log ({exc.strerror or exc}); no output was written{kept}",
            hint="free some space or choose another OUT, then run 'mhbp log recover' again",
        ) from None
    finally:
        if writer is not None:
            writer.abandon()
        with contextlib.suppress(OSError):
            temp.unlink(missing_ok=True)
    return before, open_log(target).status()


def _flush_seconds(reader: LogReader) -> float:
    settings = reader.metadata.get(fmt.WRITER_METADATA, {})
    try:
        flush_ns = int(settings.get("flush_ns", "1000000000"))
    except ValueError:
        flush_ns = 1_000_000_000
    return flush_ns / 1e9 if flush_ns > 0 else 1.0


def _chunk_size(reader: LogReader) -> int:
    settings = reader.metadata.get(fmt.WRITER_METADATA, {})
    try:
        size = int(settings.get("chunk_size", str(fmt.CHUNK_SIZE)))
    except ValueError:
        size = fmt.CHUNK_SIZE
    return size if 1024 <= size <= fmt.CHUNK_SIZE else fmt.CHUNK_SIZE
