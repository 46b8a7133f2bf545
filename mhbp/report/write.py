"""``mhbp report``: the experiments side by side, from their Parquet tables.

For each run (an ``.mcap`` log, projected into tables first, or a folder the table projector
wrote) it computes the figures of issue 7 — cycles; decided / brainstormed / babbled / perceived /
nothing; similar states found; best path values; rewards and pain — and writes into the output
folder ``report.md`` (the table, then per experiment what the thesis reported next to what the
run shows), ``report.csv`` (the same figures, one row per run) and four PNG plots.

Everything is loaded and computed before the first file is written, so bad input leaves no
partial report.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from mhbp.report import plots
from mhbp.report.figures import OUTCOMES, RunFigures, RunTables, compute, describe
from mhbp.report.load import load_runs
from mhbp.report.minute_curves import curves
from mhbp.report.minute_curves import plot as plot_minutes
from mhbp.report.claims import NOT_AVAILABLE, Claims, seeds_text, shipped_claims
from mhbp.report.claims_stats import METHOD
from mhbp.report.thesis_claims import CLAIMS, Verdict, verdict_of_log

MINUTE_CURVES = ("experiment-11",)
"""Experiments whose logs get per-simulated-minute curves (the thesis ran 11 for 3 hours)."""
from mhbp.errors import MhbpError
from mhbp.outputs import disk_full, is_disk_full
from mhbp.paths import LOGS_DIR, shown

DEFAULT_OUT = Path("out/report")


@dataclass(frozen=True)
class Report:
    """What ``write_report`` wrote."""

    out_dir: Path
    markdown: Path
    csv: Path
    plots: list[Path]
    figures: list[RunFigures]
    runs: list[RunTables] = field(default_factory=list)
    """The runs reported on, in report order (``log_status`` says when a log was truncated)."""
    verdicts: dict[str, Verdict] = field(default_factory=dict)
    """Run id → the verdict against its experiment's thesis claim (runs read from an .mcap log)."""
    minutes: dict[str, list[dict]] = field(default_factory=dict)
    """Run id → per-simulated-minute curves of an experiment-11 log (``minute_curves``)."""
    claims: Claims | None = None
    """The shares of seeds on which each claim holds (``data/claims.json``), None where there is none."""


def default_logs() -> list[Path]:
    """The shipped logs, ``data/logs/experiment-*.mcap``, by name."""
    return sorted(LOGS_DIR.glob("experiment-*.mcap"))


def _labels(figs: Sequence[RunFigures]) -> list[str]:
    """Experiment names, with the run id added where one experiment appears more than once."""
    seen = Counter(f.experiment for f in figs)
    return [f.experiment if seen[f.experiment] == 1 else f"{f.experiment} ({f.run_id})" for f in figs]


def _cell(value: object) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.2f}"
    return str(value)


def render_csv(figs: Sequence[RunFigures]) -> str:
    """``report.csv``: one row per run, empty cells where a figure does not exist."""
    rows = [f.row() for f in figs]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if v is None else v for k, v in row.items()})
    return buf.getvalue()


def render_markdown(
    runs: Sequence[RunTables], figs: Sequence[RunFigures], labels: Sequence[str],
    verdicts: dict[str, Verdict] | None = None,
    claims: Claims | None = None,
) -> str:
    """``report.md``: the figures table (with the thesis verdict and the share of seeds on which
    the claim holds), thesis vs this run per experiment with the claim's check and evidence, then
    the plots."""
    verdicts = verdicts or {}
    head = ["experiment", "thesis", "seeds", "cycles", *OUTCOMES, "similar mean", "similar max", "best max", "best mean",
            "rewards", "reward sum", "pain felt", "pain recorded"]
    lines = [
        "# mHBP experiments side by side",
        "",
        "Counts of Decision Engine outcomes per run; *similar* = similar past states found per cycle; "
        "*best* = the best candidate path value of a cycle (cycles with no candidate left out); "
        "*rewards* = tutor and painless-move feedback (penalties from the tutor included, pain not); "
        "*pain felt* = micro-actions clipped at a joint limit, *recorded* = those that became a penalty; "
        "*thesis* = ✔ when the run shows what the thesis reported (the check of "
        "`mhbp/report/thesis_claims.py`, read from the log), ✘ when not, – for tables without a log; "
        + (f"*seeds* = on how many of seeds {seeds_text(claims.seeds)} the experiment's claim holds, at each simulated length "
           "measured (`data/claims.json`, written by `mhbp verify-thesis --seeds`)." if claims is not None
           else f"*seeds* = the share of seeds on which the claim holds: {NOT_AVAILABLE}."),
        "",
        "| " + " | ".join(head) + " |",
        "|" + "|".join("---" if i == 0 else "---:" for i in range(len(head))) + "|",
    ]
    for label, f in zip(labels, figs):
        v = verdicts.get(f.run_id)
        cells = [label, v.mark if v else "–", claims.cell(f.experiment) if claims else "n/a", f.cycles, *(f.outcomes.get(o, 0) for o in OUTCOMES), f.similar_mean, f.similar_max,
                 f.best_max, f.best_mean, f.rewards_count, f.rewards_sum, f.pain_felt, f.pain_recorded]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    lines += ["", "## Thesis versus this run", ""]
    for label, f, run in zip(labels, figs, runs):
        claim, v = CLAIMS.get(f.experiment), verdicts.get(f.run_id)
        check = [f"- **Check:** {v.mark} {claim.check} — {v.evidence}"] if claim and v else []
        rows = claims.for_experiment(f.experiment) if claims else []
        if rows:
            check.append("- **Across seeds:** holds on " + "; ".join(f"{r.share.text()} at {r.sim_seconds:g} s" for r in rows)
                         + f" (seeds {seeds_text(claims.seeds)}; {METHOD})")
        lines += [
            f"### {label}",
            "",
            f"- **Thesis:** {f.thesis_result or '(no thesis result in this run’s config)'}",
            f"- **This run:** {describe(f)}",
            *check,
            f"- run `{f.run_id}`, seed {f.seed}, from `{run.source}`"
            + (f" — **the log is {run.log_status}**" if run.log_status else ""),
            "",
        ]
    lines += ["## Plots", ""]
    for name in plots.PLOTS:
        lines += [f"![{name[:-4].replace('_', ' ')}]({name})", ""]
    return "\n".join(lines)


def _slug(label: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in label)


def render_minutes(figs: Sequence[RunFigures], labels: Sequence[str], minutes: dict[str, list[dict]],
                   files: dict[str, str]) -> str:
    """The per-simulated-minute section: for each long experiment-11 run its plot and numbers."""
    lines: list[str] = []
    for f, label in zip(figs, labels):
        rows = minutes.get(f.run_id)
        if not rows:
            continue
        lines += ["", f"## {label}: per simulated minute", "",
                  "Hand over head = seconds of the minute with the right hand above the head (from the "
                  "logged joint states, body frame); tutor rewards and decided cycles per minute.", "",
                  f"![{label} per minute]({files[f.run_id]})", "",
                  "| minute | hand over head s | tutor rewards | decisions | cycles |", "|---:|---:|---:|---:|---:|"]
        lines += [f"| {r['minute']} | {r['hand_over_head_s']:.1f} | {r['tutor_rewards']} | {r['decisions']} | {r['cycles']} |"
                  for r in rows]
    return "\n".join(lines) + ("\n" if lines else "")


_SHIPPED = object()


def write_report(inputs: Sequence[Path], out_dir: Path = DEFAULT_OUT, *, work_dir: Path | None = None,
                 claims: Claims | None | object = _SHIPPED) -> Report:
    """Load every run, compute the figures, then write the report into ``out_dir``; ``claims``:
    the shares of seeds to show (default: ``data/claims.json`` where this checkout has one)."""
    if not inputs:
        raise MhbpError(
            f"no logs to report on: none given and no {shown(LOGS_DIR)}/experiment-*.mcap",
            hint="record one with `mhbp record experiment-01`, or pass LOGS",
        )
    existing = next(p for p in (out_dir, *out_dir.parents) if p.exists())
    if not existing.is_dir():  # checked first: the plots take a while
        raise MhbpError(f"-o {out_dir}: {existing} is a file, not a folder", hint="give a folder for the report")
    runs: list[RunTables] = []
    verdicts: dict[str, Verdict] = {}
    minutes: dict[str, list[dict]] = {}
    with tempfile.TemporaryDirectory(prefix="mhbp-report-", dir=work_dir) as scratch:
        for i, path in enumerate(inputs):
            for run in load_runs(Path(path), Path(scratch) / f"{i:03d}"):
                run.source = shown(Path(path))
                runs.append(run)
            if Path(path).suffix == ".mcap":
                events, v = verdict_of_log(Path(path))
                if v is not None:
                    verdicts[events.header.run_id] = v
                if events.header.experiment in MINUTE_CURVES:
                    from recorders.reader import open_log  # deferred: only for experiment-11 logs

                    minutes[events.header.run_id] = curves(open_log(Path(path)).events()).rows()
    shares: Claims | None = shipped_claims() if claims is _SHIPPED else claims  # type: ignore[assignment]
    runs.sort(key=lambda r: (r.experiment, r.run_id))
    figs = [compute(run) for run in runs]
    labels = _labels(figs)
    minute_plots = {f.run_id: f"minutes_{_slug(label)}.png" for f, label in zip(figs, labels) if f.run_id in minutes}
    markdown = render_markdown(runs, figs, labels, verdicts, shares) + render_minutes(figs, labels, minutes, minute_plots)
    table = render_csv(figs)

    out_dir.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".report-", dir=out_dir))
    try:
        (staging / "report.md").write_text(markdown, encoding="utf-8")
        (staging / "report.csv").write_text(table, encoding="utf-8")
        plots.write_all(runs, figs, labels, staging)
        for f, label in zip(figs, labels):
            if f.run_id in minute_plots:
                plot_minutes(minutes[f.run_id], staging / minute_plots[f.run_id], f"{label}: per simulated minute")
        names = ["report.md", "report.csv", *plots.PLOTS, *minute_plots.values()]
        for name in names:
            os.replace(staging / name, out_dir / name)
    except BaseException as exc:
        if is_disk_full(exc):
            raise disk_full(out_dir) from None
        raise
    finally:
        for leftover in staging.iterdir():
            leftover.unlink()
        staging.rmdir()
    return Report(
        out_dir=out_dir,
        markdown=out_dir / "report.md",
        csv=out_dir / "report.csv",
        plots=[out_dir / name for name in (*plots.PLOTS, *minute_plots.values())],
        figures=figs,
        runs=runs,
        verdicts=verdicts,
        minutes=minutes,
        claims=shares,
    )
