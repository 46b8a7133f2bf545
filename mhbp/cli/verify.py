"""``mhbp verify-thesis``: does each run show what the thesis reported for its experiment?

With LOGS (or nothing: the shipped logs) it judges those logs one by one. With ``--seeds`` it
records each experiment over the seeds (:mod:`mhbp.report.claims_run`) and says, per experiment,
on what share of the seeds its claim holds.
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors
from mhbp.errors import ConfigError, LogError
from mhbp.paths import LOGS_DIR, REPO_ROOT, SHIPPED_LOGS_NOTE


@one_line_errors
def verify_thesis(
    logs: list[Path] = typer.Argument(
        None,
        help="MCAP logs to judge (default: the shipped logs, data/logs/*.mcap). Not with --seeds.",
        show_default=False,
    ),
    seeds: str = typer.Option(
        None, "--seeds", show_default=False,
        help="Record each experiment on these seeds (a range and/or a list, e.g. 0-9 or 0,3,5-7) with the "
             "scripted tutor and say on what share of them its claim holds, instead of judging LOGS.",
    ),
    only: list[str] = typer.Option(
        None, "--only", show_default=False,
        help="With --seeds: only this experiment (repeatable), e.g. --only experiment-11. Default: all twelve.",
    ),
    sim_seconds: float = typer.Option(
        None, "--sim-seconds", show_default=False,
        help="With --seeds: simulated seconds of every run (default: each experiment's shipped length, "
             "mhbp/replay/shipped.py).",
    ),
    length: str = typer.Option(
        "shipped", "--length",
        help="With --seeds: 'shipped' (each shipped log's length), 'thesis' (the thesis's own length where it "
             "gave one: experiment 11's three hours, 10800 s; the shipped one elsewhere) or 'both'.",
    ),
    output: Path = typer.Option(
        None, "-o", "--output", show_default=False,
        help="With --seeds: the folder for the logs (one sweep folder per experiment and length), claims.json "
             "and claims.md.",
    ),
    workers: int = typer.Option(
        1, "--workers",
        help="With --seeds: runs at once; 1 records them one after another in this process, more starts a "
             "local Ray with that many workers. The logs are the same either way.",
    ),
    resume: bool = typer.Option(
        False, "--resume",
        help="With --seeds: keep every complete log already in the folder (same header) and record only the "
             "missing ones; a finished folder is judged again without recording anything.",
    ),
    min_share: float = typer.Option(
        None, "--min-share", show_default=False,
        help="With --seeds: the share of seeds each experiment's claim must hold on, or the command exits 1 "
             "(default 0.8).",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="With --seeds: no progress bar or per-run lines."),
) -> None:
    """Judge runs against the thesis: for each log, the claim of its experiment (chapter 4, in
    mhbp/report/thesis_claims.py) is checked over the log's events, and one line is printed per
    log: ✔ or ✘, the experiment, and the evidence (the counts the check looked at). Exits 1 when
    any log breaks its experiment's claim, 0 when all hold. A log of a config the thesis has no
    claim for is listed as '–' and does not fail.

    With --seeds it measures how robust each claim is: every experiment is recorded on every seed
    (through the sweep machinery, with no Neo4j graph), each log is judged, and DIR/claims.json
    and DIR/claims.md give per experiment and length the share of seeds on which the claim holds,
    with an exact 95% interval (Clopper–Pearson), and each failing seed with its evidence. Exits 1
    when an experiment's share is below --min-share.

    Example: mhbp verify-thesis --seeds 0-9 --only experiment-09 -o out/claims"""
    if seeds is None:
        given = [name for name, value in (("--only", only), ("--sim-seconds", sim_seconds), ("-o", output),
                                          ("--min-share", min_share), ("--resume", resume or None),
                                          ("--length", None if length == "shipped" else length),
                                          ("--workers", None if workers == 1 else workers)) if value]
        if given:
            raise ConfigError(f"{given[0]} applies only with --seeds", hint="e.g. mhbp verify-thesis --seeds 0-9 -o out/claims")
        _judge_logs(logs)
        return
    if logs:
        raise ConfigError(f"--seeds records new runs: it takes no LOGS (got {logs[0]})",
                          hint="judge logs with 'mhbp verify-thesis LOGS…', or measure seeds with --seeds and -o DIR")
    _measure_seeds(seeds, only, sim_seconds, length, output, workers, resume, min_share, quiet)


def _judge_logs(logs: list[Path] | None) -> None:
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


def _measure_seeds(seeds: str, only: list[str] | None, sim_seconds: float | None, length: str, output: Path | None,
                   workers: int, resume: bool, min_share: float | None, quiet: bool) -> None:
    # deferred: command body; 'mhbp --help' stays fast
    from rich.console import Console
    from mhbp.report.claims import DEFAULT_MIN_SHARE
    from mhbp.report.claims_run import check_out_dir, plan_claims, row_line, run_claims, select_experiments
    from mhbp.sweep.execute import SweepError
    from mhbp.sweep.tasks import parse_seeds

    if output is None:
        raise ConfigError("--seeds needs -o DIR: the folder for the logs, claims.json and claims.md", hint="e.g. -o out/claims")
    share = DEFAULT_MIN_SHARE if min_share is None else min_share
    if not math.isfinite(share) or not 0.0 <= share <= 1.0:
        raise ConfigError(f"--min-share {share!r} must be a share between 0 and 1", hint="e.g. --min-share 0.8")
    if isinstance(workers, bool) or workers < 1:
        raise SweepError(f"--workers {workers!r} must be a whole number >= 1")
    names = select_experiments(only)
    seed_list = parse_seeds(seeds)
    plan = plan_claims(names, seed_list, length=length, sim_seconds=sim_seconds)
    check_out_dir(output, plan, resume=resume)
    lengths = ", ".join(t.label for t in plan.targets) if len(plan.targets) <= 3 else f"{len(names)} experiment(s)" + (
        f" at {len(plan.targets)} lengths" if len(plan.targets) > len(names) else "")
    typer.echo(f"verify-thesis: {lengths} × {len(seed_list)} seed(s) = {plan.tasks} run(s) into {output}/")
    progress = not quiet and Console(stderr=True).is_terminal
    result = run_claims(plan, output, workers=workers, resume=resume, min_share=share, progress=progress,
                        echo=(lambda _: None) if quiet else typer.echo)
    if quiet:
        for row in result.claims.rows:
            typer.echo(row_line(row, share))
    typer.echo(f"verify-thesis: {plan.tasks} run(s) in {result.wall_seconds:.1f} s wall ({len(result.recorded)} recorded, "
               f"{len(result.reused)} kept from an earlier run); wrote " + ", ".join(p.name for p in result.files)
               + f" in {result.out_dir}/")
    below = result.claims.below()
    if below:
        typer.echo(f"below --min-share {share:g}: " + ", ".join(f"{r.experiment} at {r.sim_seconds:g} s ({r.share.held}/{r.share.n})"
                                                       for r in below))
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add ``mhbp verify-thesis`` to the root app."""
    app.command("verify-thesis")(verify_thesis)
