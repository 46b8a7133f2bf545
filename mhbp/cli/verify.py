"""``mhbp verify-thesis [LOGS…]``: does each run show what the thesis reported for its experiment?"""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import LogError
from mhbp.paths import LOGS_DIR, REPO_ROOT, SHIPPED_LOGS_NOTE


@one_line_errors
def verify_thesis(
    logs: list[Path] = typer.Argument(
        None,
        help="MCAP logs to judge (default: the shipped logs, data/logs/*.mcap).",
        show_default=False,
    ),
) -> None:
    """Judge runs against the thesis: for each log, the claim of its experiment (chapter 4, in
    mhbp/report/thesis_claims.py) is checked over the log's events, and one line is printed per
    log: ✔ or ✘, the experiment, and the evidence (the counts the check looked at). Exits 1 when
    any log breaks its experiment's claim, 0 when all hold. A log of a config the thesis has no
    claim for is listed as '–' and does not fail."""
    from mhbp.report.thesis_claims import claim_for, verdict_of_log  # deferred: reads the engines and projections, only when run

    paths = list(logs or sorted(LOGS_DIR.glob("*.mcap")))
    if not paths:
        hint = "pass LOGS, or run 'mhbp ship-logs'" if REPO_ROOT is not None else f"pass LOGS ({SHIPPED_LOGS_NOTE})"
        raise LogError(f"no logs to judge: none given and none in {LOGS_DIR}", hint=hint)
    for path in paths:
        if not path.is_file():
            raise LogError(f"no log file at {path}", hint="give the path of an .mcap log written by 'mhbp record'")
    judged = [(path, *verdict_of_log(path)) for path in paths]  # all read before anything is printed
    broken = 0
    for path, run, verdict in judged:
        name = run.header.experiment
        if verdict is None:
            typer.echo(f"– {name:14s} no thesis claim for this experiment  ({path.name})")
            continue
        broken += not verdict.holds
        claim = claim_for(name)
        typer.echo(f"{verdict.mark} {name:14s} {claim.check if claim else ''}: {verdict.evidence}  ({path.name})")
    typer.echo(f"{len(judged) - broken} of {len(judged)} log(s) show what the thesis reported")
    if broken:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add ``mhbp verify-thesis`` to the root app."""
    app.command("verify-thesis")(verify_thesis)
