"""``mhbp sweep``: many seeds and settings of one experiment, each a recording, on Ray."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors


@one_line_errors
def sweep_command(
    target: str = typer.Argument(
        ..., metavar="EXPERIMENT|CONFIG",
        help="An experiment name (baseline, experiment-01 … experiment-11; see 'mhbp experiments') or the path of a TOML config.",
    ),
    seeds: str = typer.Option(..., "--seeds", help="Seeds to run: a range and/or a list, e.g. 0-9 or 0,3,5-7."),
    sets: list[str] = typer.Option(
        None, "--set", metavar="KEY=V1,V2",
        help="A config key (section.key, as in the TOML files) and the values to try, e.g. "
             "--set decision.max_hops=2,4. Repeat for more keys: the tasks are every seed times every combination.",
    ),
    sim_seconds: float = typer.Option(None, "--sim-seconds", help="Simulated seconds per run (default: the config's run.sim_seconds)."),
    tutor: str = typer.Option(None, "--tutor", help="'scripted' or 'none' (a sweep cannot have a human tutor). Default: the config's tutor.kind."),
    body: str = typer.Option(None, "--body", help="The body: 'atlas' (shipped) or the path of another MJCF .xml file."),
    output: Path = typer.Option(
        ..., "-o", "--output",
        help="Folder for the logs (<run id>.mcap) and sweep.json; created if missing (its parent folder must exist), "
             "and locked while the sweep runs (a second sweep into it at once is refused).",
    ),
    workers: int = typer.Option(
        None, "--workers", show_default=False,
        help="CPUs of the local Ray instance, i.e. tasks that run at once (default and most: this machine's CPU count; "
             "ignored with --address).",
    ),
    graph: str = typer.Option(
        "live", "--graph", metavar="live|after|none",
        help="Each task's 'mhbp record --graph': 'live' or 'after' write its Neo4j graph (every worker then needs the "
             "server), 'none' writes none, so no worker needs Neo4j at all. The logs are the same whichever.",
    ),
    address: str = typer.Option(
        None, "--address", envvar="RAY_ADDRESS",
        help="Join a running Ray cluster (e.g. 10.0.0.5:6379, started there with 'ray start --head') instead of starting a local one. Also read from RAY_ADDRESS.",
    ),
    project: bool = typer.Option(False, "--project", help="Afterwards project every log into Neo4j and into Parquet tables (DIR/tables)."),
    resume: bool = typer.Option(False, "--resume", help="Keep the complete logs already in the folder (same header) and record only the rest."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Run many recordings at once: every seed times every combination of --set values, each
    task a 'mhbp record' on Ray (a local instance, or a cluster with --address). Each log is
    byte-identical to recording that task alone, whatever the number of workers. A failed task is
    reported and the others go on; Ctrl-C stops cleanly and --resume finishes the sweep.
    Aggregate the results with 'mhbp report DIR'."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.run.options import check_graph_mode
    from mhbp.sweep.run import local_cpus, run_sweep
    from mhbp.sweep.tasks import parse_seeds, plan_sweep

    plan = plan_sweep(target, parse_seeds(seeds), list(sets or ()), sim_seconds=sim_seconds, tutor=tutor, body=body)
    for task in plan.tasks:
        check_graph_mode(task.config, graph)
    typer.echo(f"sweep {plan.base.experiment}: {len(plan.tasks)} task(s) = {len({t.seed for t in plan.tasks})} seed(s)"
               f" × {len(plan.tasks) // max(1, len({t.seed for t in plan.tasks}))} setting(s), {plan.base.run.sim_seconds:g} s simulated each")
    if workers is None:
        workers = local_cpus()
    run_sweep(plan, output, workers=workers, address=address, resume=resume, progress=not quiet, echo=typer.echo, graph=graph)
    if project:
        # deferred: command body; 'mhbp --help' stays fast
        from mhbp.sweep.project import project_sweep

        project_sweep(output, progress=not quiet, echo=typer.echo)


def register(app: typer.Typer) -> None:
    """Add ``mhbp sweep`` to the root app."""
    app.command("sweep")(sweep_command)
