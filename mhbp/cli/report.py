"""``mhbp report``: the experiments side by side (table, thesis comparison, plots)."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import MhbpError

DEFAULT_OUT = Path("out/report")  # kept equal to mhbp.report.DEFAULT_OUT (checked by a test)


@one_line_errors
def report(
    logs: list[Path] = typer.Argument(
        None,
        help=(
            "Runs to compare: .mcap logs (projected into Parquet tables on the fly) or folders of "
            "Parquet tables written by `mhbp project --tables`. Default: data/logs/experiment-*.mcap. "
            "A sweep folder (written by `mhbp sweep -o DIR`) is aggregated across seeds instead: "
            "per experiment and --set values, means with 95% bootstrap intervals and plots with bands."
        ),
        show_default=False,
    ),
    out: Path = typer.Option(
        None, "-o", "--out",
        help=f"Folder for the report files and PNG plots (default: {DEFAULT_OUT}, or DIR/report for a sweep folder DIR).",
        show_default=False,
    ),
) -> None:
    """Compare experiments: a table of per-run figures, what the thesis reported next to what
    each run shows, and plots of rewards, pain, outcomes, similar states and path values.
    Given sweep folders, aggregate their runs across seeds instead."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.report.sweep import is_sweep

    inputs = list(logs or [])
    sweeps = [p for p in inputs if is_sweep(p)]
    if sweeps:
        _sweep_report(inputs, sweeps, out)
        return
    # deferred: matplotlib is heavy; 'mhbp --help' stays fast
    from mhbp.report.write import default_logs, write_report

    inputs = inputs or default_logs()
    result = write_report(inputs, out if out is not None else DEFAULT_OUT)
    for run in result.runs:
        if run.log_status:
            typer.echo(f"warning: {run.source}: {run.log_status}", err=True)
    typer.echo(f"report on {len(result.figures)} run(s) written to {result.out_dir}/")
    # deferred: the claims records, only when a report was written
    from mhbp.report.claims import NOT_AVAILABLE

    for fig in result.figures:
        v = result.verdicts.get(fig.run_id)
        if v is not None:
            seeds = f"  · seeds: {result.claims.cell(fig.experiment)}" if result.claims else ""
            typer.echo(f"  {v.mark} {fig.experiment:14s} {v.evidence}{seeds}")
    if result.claims is None:
        typer.echo(f"  shares of seeds on which each claim holds: {NOT_AVAILABLE}")
    for path in (result.markdown, result.csv, *result.plots):
        typer.echo(f"  {path.name}")


def _sweep_report(inputs: list[Path], sweeps: list[Path], out: Path | None) -> None:
    # deferred: matplotlib is heavy; 'mhbp --help' stays fast
    from mhbp.report.sweep import write_sweep_report

    others = [p for p in inputs if p not in sweeps]
    if others:
        raise MhbpError(f"{others[0]} is not a sweep folder, but {sweeps[0]} is",
                        hint="report on sweep folders or on logs, not both at once")
    result = write_sweep_report(sweeps, out if out is not None else sweeps[0] / "report")
    for line in result.left_out:
        typer.echo(f"warning: left out {line}", err=True)
    runs = sum(len(g.run_ids) for g in result.groups)
    typer.echo(f"sweep report on {runs} run(s) in {len(result.groups)} group(s) written to {result.out_dir}/")
    for group in result.groups:
        typer.echo(f"  {group.label}: {len(group.run_ids)} run(s)")
    for path in result.files:
        typer.echo(f"  {path.name}")


def register(app: typer.Typer) -> None:
    """Add ``mhbp report`` to the root app."""
    app.command("report")(report)
