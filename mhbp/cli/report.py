"""``mhbp report``: the experiments side by side (table, thesis comparison, plots)."""

from __future__ import annotations

from pathlib import Path

import typer

DEFAULT_OUT = Path("out/report")  # kept equal to mhbp.report.DEFAULT_OUT (checked by a test)


def report(
    logs: list[Path] = typer.Argument(
        None,
        help=(
            "Runs to compare: .mcap logs (projected into Parquet tables on the fly) or folders of "
            "Parquet tables written by `mhbp project --tables`. Default: data/logs/experiment-*.mcap."
        ),
        show_default=False,
    ),
    out: Path = typer.Option(DEFAULT_OUT, "-o", "--out", help="Folder for report.md, report.csv and the PNG plots."),
) -> None:
    """Compare experiments: a table of per-run figures, what the thesis reported next to what
    each run shows, and plots of rewards, pain, outcomes, similar states and path values."""
    from mhbp.report.write import default_logs, write_report  # matplotlib is heavy: import on use

    inputs = list(logs) if logs else default_logs()
    result = write_report(inputs, out)
    for run in result.runs:
        if run.log_status:
            typer.echo(f"warning: {run.source}: {run.log_status}", err=True)
    typer.echo(f"report on {len(result.figures)} run(s) written to {result.out_dir}/")
    for path in (result.markdown, result.csv, *result.plots):
        typer.echo(f"  {path.name}")


def register(app: typer.Typer) -> None:
    """Add ``mhbp report`` to the root app."""
    app.command("report")(report)
