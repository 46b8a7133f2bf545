"""The thesis's claims across seeds: per experiment and length, on how many seeds the claim holds.

``mhbp verify-thesis --seeds`` (:mod:`mhbp.report.claims_run`) records each experiment over the
seeds, judges every log with its claim (:mod:`mhbp.report.thesis_claims`) and writes
``DIR/claims.json`` and ``DIR/claims.md`` from the :class:`ClaimRow` records here. ``mhbp report``
and the README read the shipped copy, ``data/claims.json`` (:func:`shipped_claims`).

Both files are computed from the logs alone (no wall times, no dates): the same logs give the
same bytes.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mhbp.errors import LogError
from mhbp.paths import DATA_DIR, REPO_ROOT
from mhbp.report.claims_stats import METHOD, Share, share_of

FORMAT = "mhbp-claims/1"
CLAIMS_JSON = "claims.json"
CLAIMS_MD = "claims.md"
SHIPPED_CLAIMS = DATA_DIR / CLAIMS_JSON
"""``data/claims.json``: the latest measurement, shipped with the repository (not with the wheel)."""
NOT_AVAILABLE = ("not available: data/claims.json ships with the repository, not the package "
                 "(run 'mhbp verify-thesis --seeds 0-9 -o DIR' to measure)")
"""What the report says about the shares when this install has no ``data/claims.json``."""
DEFAULT_MIN_SHARE = 0.8

THESIS_SECONDS: dict[str, float] = {
    # 4.11: "In this experiment we run the Decision Engine for 3 hours"
    "experiment-11": 10800.0,
}
"""Experiment → the simulated length the thesis itself ran it for (the only one it states)."""

LENGTHS = ("shipped", "thesis", "both")
"""``--length``: the shipped logs' lengths, the thesis's own where it gave one, or each of both."""


@dataclass(frozen=True)
class SeedVerdict:
    """One seed's run of one experiment at one length, judged."""

    seed: int
    holds: bool
    evidence: str
    run_id: str
    log: str
    """The log, relative to the folder ``claims.json`` is in."""


@dataclass(frozen=True)
class ClaimRow:
    """One experiment at one length over the seeds."""

    experiment: str
    length: str
    """``shipped`` (the shipped log's length), ``thesis`` (the thesis's own) or ``given`` (``--sim-seconds``)."""
    sim_seconds: float
    verdicts: tuple[SeedVerdict, ...]

    @property
    def share(self) -> Share:
        return share_of([v.holds for v in self.verdicts])

    @property
    def failing(self) -> tuple[SeedVerdict, ...]:
        return tuple(v for v in self.verdicts if not v.holds)

    @property
    def seeds(self) -> tuple[int, ...]:
        return tuple(v.seed for v in self.verdicts)

    def below(self, min_share: float) -> bool:
        return self.share.share < min_share

    def length_text(self) -> str:
        """``600 s`` or ``10800 s (thesis)``."""
        return f"{self.sim_seconds:g} s" + ("" if self.length == "shipped" else f" ({self.length})")


@dataclass(frozen=True)
class Claims:
    """What ``claims.json`` holds."""

    rows: tuple[ClaimRow, ...]
    seeds: tuple[int, ...]
    min_share: float
    tutor: str
    versions: dict[str, str]

    def for_experiment(self, experiment: str) -> list[ClaimRow]:
        return [r for r in self.rows if r.experiment == experiment]

    def cell(self, experiment: str) -> str:
        """The report's and README's cell for ``experiment`` (:func:`share_cell`)."""
        return share_cell(self.for_experiment(experiment), self.seeds)

    def below(self) -> list[ClaimRow]:
        return [r for r in self.rows if r.below(self.min_share)]


def seeds_text(seeds: Sequence[int]) -> str:
    """``0-9`` or ``0,2,5-7``: runs of consecutive seeds."""
    parts: list[str] = []
    ordered = sorted(seeds)
    i = 0
    while i < len(ordered):
        j = i
        while j + 1 < len(ordered) and ordered[j + 1] == ordered[j] + 1:
            j += 1
        parts.append(str(ordered[i]) if i == j else f"{ordered[i]}-{ordered[j]}")
        i = j + 1
    return ",".join(parts)


# ---------------------------------------------------------------------- claims.json

def to_json(claims: Claims) -> dict[str, Any]:
    """The ``claims.json`` document."""
    rows = []
    for row in claims.rows:
        share = row.share
        rows.append({
            "experiment": row.experiment,
            "length": row.length,
            "sim_seconds": row.sim_seconds,
            "seeds": len(row.verdicts),
            "held": share.held,
            "share": round(share.share, 4),
            "interval": [round(share.low, 4), round(share.high, 4)],
            "below_min_share": row.below(claims.min_share),
            "failing_seeds": [v.seed for v in row.failing],
            "runs": [{"seed": v.seed, "holds": v.holds, "evidence": v.evidence, "run_id": v.run_id, "log": v.log}
                     for v in row.verdicts],
        })
    return {
        "format": FORMAT,
        "interval": METHOD,
        "seeds": list(claims.seeds),
        "min_share": claims.min_share,
        "tutor": claims.tutor,
        "versions": dict(claims.versions),
        "experiments": rows,
    }


def _fail(path: Path, what: str) -> LogError:
    return LogError(f"{path}: {what}", hint="write it again with 'mhbp verify-thesis --seeds 0-9 -o DIR'")


def from_json(doc: Any, path: Path) -> Claims:
    """A ``claims.json`` document as :class:`Claims` (a malformed one is one :class:`LogError`)."""
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise _fail(path, f"not an {FORMAT} document")
    try:
        rows = tuple(
            ClaimRow(
                experiment=str(r["experiment"]), length=str(r["length"]), sim_seconds=float(r["sim_seconds"]),
                verdicts=tuple(SeedVerdict(seed=int(v["seed"]), holds=bool(v["holds"]), evidence=str(v["evidence"]),
                                           run_id=str(v["run_id"]), log=str(v["log"])) for v in r["runs"]),
            )
            for r in doc["experiments"]
        )
        claims = Claims(rows=rows, seeds=tuple(int(s) for s in doc["seeds"]), min_share=float(doc["min_share"]),
                        tutor=str(doc["tutor"]), versions={str(k): str(v) for k, v in dict(doc["versions"]).items()})
    except (KeyError, TypeError, ValueError) as exc:
        raise _fail(path, f"malformed ({type(exc).__name__}: {exc})") from None
    empty = next((r for r in rows if not r.verdicts), None)
    if empty is not None:
        raise _fail(path, f"{empty.experiment} at {empty.sim_seconds:g} s has no runs")
    return claims


def load_claims(path: Path) -> Claims:
    """Read a ``claims.json``."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LogError(f"no {CLAIMS_JSON} at {path}", hint="write one with 'mhbp verify-thesis --seeds 0-9 -o DIR'") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _fail(Path(path), f"unreadable ({exc})") from None
    return from_json(doc, Path(path))


def shipped_claims() -> Claims | None:
    """``data/claims.json`` of this checkout, or None where there is none (an installed wheel)."""
    if REPO_ROOT is None or not SHIPPED_CLAIMS.is_file():
        return None
    return load_claims(SHIPPED_CLAIMS)


def share_cell(rows: Sequence[ClaimRow], seeds: Sequence[int] | None = None) -> str:
    """The report's and README's cell: ``9/10 at 60 s`` (each length of an experiment, ``·``-joined),
    naming a row's seeds when they are not all of ``seeds``: ``2/2 at 10800 s (seeds 1,5)``."""
    def one(r: ClaimRow) -> str:
        only = "" if seeds is None or r.seeds == tuple(seeds) else f" (seeds {seeds_text(r.seeds)})"
        return f"{r.share.held}/{r.share.n} at {r.sim_seconds:g} s{only}"

    return " · ".join(one(r) for r in rows) or "–"


def merge(parts: Sequence[Claims], min_share: float | None = None) -> Claims:
    """One :class:`Claims` of the rows of several (e.g. the shipped lengths on seeds 0-9 and the
    thesis's length on the seeds a machine had time for); an experiment at a length given twice is
    refused. ``seeds`` is every seed of any row; ``min_share`` the first part's unless given."""
    if not parts:
        raise ValueError("nothing to merge")
    seen: set[tuple[str, float]] = set()
    rows: list[ClaimRow] = []
    for part in parts:
        for row in part.rows:
            key = (row.experiment, row.sim_seconds)
            if key in seen:
                raise LogError(f"{row.experiment} at {row.sim_seconds:g} s is in two of the claims files",
                               hint="merge files of different experiments or lengths")
            seen.add(key)
            rows.append(row)
    if len({tuple(sorted(p.versions.items())) for p in parts}) > 1:
        raise LogError("the claims files were measured with other versions", hint="measure them again with one installation")
    seeds = tuple(sorted({s for r in rows for s in r.seeds}))
    return Claims(rows=tuple(rows), seeds=seeds, min_share=parts[0].min_share if min_share is None else min_share,
                  tutor=parts[0].tutor, versions=dict(parts[0].versions))


# ---------------------------------------------------------------------- claims.md

def to_markdown(claims: Claims) -> str:
    """``claims.md``: the table of shares, then every failing seed with its evidence."""
    from mhbp.report.thesis_claims import CLAIMS  # deferred: the claims table loads the event types

    lines = [
        "# The thesis's claims across seeds",
        "",
        f"Each experiment recorded on seeds {seeds_text(claims.seeds)} with the {claims.tutor} tutor, each log "
        "judged by its experiment's claim (`mhbp/report/thesis_claims.py`). *Share* = the seeds on which the "
        f"claim holds; the interval is {METHOD}. An experiment below a share of {claims.min_share:g} is marked ✘.",
        "",
        "| experiment | length | holds on | share | 95% interval | check |",
        "|---|---:|---:|---:|---|---|",
    ]
    for row in claims.rows:
        share = row.share
        mark = "✘" if row.below(claims.min_share) else "✔"
        check = CLAIMS[row.experiment].check if row.experiment in CLAIMS else ""
        only = "" if row.seeds == tuple(claims.seeds) else f" (seeds {seeds_text(row.seeds)})"
        lines.append(f"| {row.experiment} | {row.length_text()} | {mark} {share.held}/{share.n}{only} | {share.share:.2f} | "
                     f"{share.low:.2f}–{share.high:.2f} | {check} |")
    failing = [r for r in claims.rows if r.failing]
    lines += ["", "## Failing seeds", ""]
    if not failing:
        lines.append("None: every claim holds on every seed.")
    for row in failing:
        lines += [f"### {row.experiment}, {row.length_text()}", ""]
        lines += [f"- seed {v.seed}: {v.evidence} (`{v.log}`)" for v in row.failing]
        lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def outputs(claims: Claims) -> dict[str, bytes]:
    """The bytes of ``claims.json`` and ``claims.md``."""
    return {
        CLAIMS_JSON: (json.dumps(to_json(claims), indent=1, ensure_ascii=False) + "\n").encode(),
        CLAIMS_MD: to_markdown(claims).encode(),
    }
