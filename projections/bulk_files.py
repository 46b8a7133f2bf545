"""The bulk importer's input files for many runs: CSV node and relationship files, written with polars.

Neo4j 5.26's importer reads CSV or Parquet; its Parquet reader takes no list columns (and no list
as text either), so the files are CSV: every string quoted (quotes doubled), a list as its items
joined by :data:`projections.bulk.ARRAY_DELIMITER`, floats in their shortest exact form, a missing
value (``action_id`` None) as an empty field, which the importer leaves out as the projector does.
One file per label and relationship type holds the header; each run adds its own data files, so
``--nodes=Action=Action.header.csv,run-0.Action.csv,…``. A file with a line break inside a value is
listed for the importer's ``--multiline-fields`` (only those pay for it).

Node ids for the importer are global integers, ``run index × 2⁴⁰ + node id`` (node ids are per run).
The relationships are the projector's: the ``sequence_rel`` chain through States and Rewards in
``(t_ns, id)`` order, ``CREATED`` from each Action to the Perceptions naming it (``created_rel``),
and ``GenericSEQUENCE`` through Actions, States and Rewards (``generic_sequence``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import polars as pl

from mhbp.errors import LogError
from projections.bulk import COLUMNS, LABELS, RunGraph

RUN_STRIDE = 2**40
"""Global node id = run index × this + node id."""
RELATIONSHIP_TYPES = ("SEQUENCE", "SpecificSEQUENCE", "CREATED", "GenericSEQUENCE")


@dataclass
class ImportFiles:
    """What the importer is given: per label and per relationship type, the header file and the data files."""

    nodes: dict[str, list[Path]] = field(default_factory=dict)
    relationships: dict[str, list[Path]] = field(default_factory=dict)
    multiline: list[Path] = field(default_factory=list)
    """Data files with a line break inside a value."""
    node_count: dict[str, int] = field(default_factory=dict)
    """Label → nodes written (what the imported store must hold)."""
    relationship_count: dict[str, int] = field(default_factory=dict)


def _header(name: str, kind: str) -> str:
    return name if kind == "string" else f"{name}:{kind}"


def write_files(runs: Sequence[RunGraph], folder: Path, on_run: Callable[[RunGraph], None] | None = None) -> ImportFiles:
    """Write every run's nodes and relationships under ``folder`` (created); returns what the importer takes."""
    folder.mkdir(parents=True, exist_ok=True)
    files = ImportFiles()
    for kind, label in LABELS.items():
        path = folder / f"{label}.header.csv"
        path.write_text(",".join([":ID", "run", *(_header(n, t) for n, t in COLUMNS[kind].items())]) + "\n", encoding="utf-8")
        files.nodes[label] = [path]
        files.node_count[label] = 0
    for rel in RELATIONSHIP_TYPES:
        path = folder / f"{rel}.header.csv"
        path.write_text(":START_ID,:END_ID\n", encoding="utf-8")
        files.relationships[rel] = [path]
        files.relationship_count[rel] = 0
    for index, run in enumerate(runs):
        _write_run(index, run, folder, files)
        if on_run is not None:
            on_run(run)
    return files


def _write_run(index: int, run: RunGraph, folder: Path, files: ImportFiles) -> None:
    offset = index * RUN_STRIDE
    frames = run.frames
    top = max((f["id"].max() for f in frames.values() if f.height), default=0)
    if top >= RUN_STRIDE:
        raise LogError(f"{run.path}: node id {top} is too large for a rebuild (at most {RUN_STRIDE - 1})",
                       hint="project this log alone with 'mhbp project LOG'")
    for kind, label in LABELS.items():
        frame = frames[kind]
        if frame.is_empty():
            continue
        data = frame.select((pl.col("id") + offset).alias(":ID"), pl.lit(run.run_id).alias("run"), pl.all())
        _write(data, folder / f"run-{index}.{label}.csv", files.nodes[label], files)
        files.node_count[label] += frame.height
    chain = _chain(frames["states"], frames["rewards"])
    _write_pairs(chain, offset, folder / f"run-{index}.{run.sequence_rel}.csv", run.sequence_rel, files)
    if run.created_rel:
        actions = frames["actions"].select(pl.col("id").alias("action_id"))
        created = frames["perceptions"].join(actions, on="action_id", how="inner")
        pairs = created.select(pl.col("action_id").alias("a"), pl.col("id").alias("b"))
        _write_pairs(pairs, offset, folder / f"run-{index}.CREATED.csv", "CREATED", files)
    if run.generic_sequence:
        generic = _chain(frames["actions"], frames["states"], frames["rewards"])
        _write_pairs(generic, offset, folder / f"run-{index}.GenericSEQUENCE.csv", "GenericSEQUENCE", files)


def _chain(*frames: pl.DataFrame) -> pl.DataFrame:
    """Consecutive ``(a, b)`` node ids of the nodes of ``frames`` in ``(t_ns, id)`` order."""
    ids = pl.concat([f.select("t_ns", "id") for f in frames]).sort("t_ns", "id")["id"]
    return pl.DataFrame({"a": ids.head(-1), "b": ids.tail(-1)})


def _write_pairs(pairs: pl.DataFrame, offset: int, path: Path, rel: str, files: ImportFiles) -> None:
    if pairs.is_empty():
        return
    data = pairs.select((pl.col("a") + offset).alias(":START_ID"), (pl.col("b") + offset).alias(":END_ID"))
    data.write_csv(path, include_header=False)
    files.relationships[rel].append(path)
    files.relationship_count[rel] += data.height


def _write(data: pl.DataFrame, path: Path, group: list[Path], files: ImportFiles) -> None:
    data.write_csv(path, include_header=False, quote_style="non_numeric", null_value="")
    group.append(path)
    text = [c for c, t in data.schema.items() if t == pl.String()]
    if text and data.select(pl.any_horizontal(pl.col(text).str.contains(r"[\r\n]")).any()).item():
        files.multiline.append(path)
