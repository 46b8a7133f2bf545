"""``mhbp benchmark``: benchmarks of the agent; ``learning`` compares learners on an episodic task."""

from __future__ import annotations

from pathlib import Path

import typer

from mhbp.cli._errors import one_line_errors

benchmark_app = typer.Typer(
    name="benchmark",
    help="Benchmarks of the agent. 'learning' compares agents (learners, baselines, an oracle) on an "
         "episodic task over many seeds, with bootstrap confidence intervals (see LEARNING.md).",
    no_args_is_help=True,
)


@one_line_errors
def learning_command(
    task: str = typer.Option(
        "arm-over-head", "--task",
        help="The episodic task: arm-over-head (keep the right hand above the head; each 20 s episode starts "
             "from one of 8 low arm poses), arm-over-head-distractor (the same with pain and painless rewards, "
             "rewards half the time) or reach (the right hand near one of 4 targets).",
    ),
    agents: str = typer.Option(
        None, "--agents", show_default=False,
        help="Comma-separated agents to compare, e.g. graph,thesis,control,oracle. Default: every agent but "
             "the deep-RL ppo and dqn, which need 'pip install mhbp[rl]' (see LEARNING.md for what each one is). 'control' is the thesis engine with its memory made "
             "useless; every other agent is also compared with it seed by seed.",
    ),
    seeds: str = typer.Option(None, "--seeds", show_default=False,
                              help="Seeds: a range and/or a list, e.g. 0-9 or 0,3,5-7 (default: the tier's)."),
    minutes: float = typer.Option(None, "--minutes", show_default=False,
                                  help="Simulated minutes per run (default: the tier's)."),
    tier: str = typer.Option(
        "full", "--tier",
        help="Default seeds and length: 'smoke' = seeds 0-2 × 3 minutes (a few CPU minutes), "
             "'full' = seeds 0-9 × 30 minutes (hours). --seeds, --minutes and --agents override it.",
    ),
    output: Path = typer.Option(..., "-o", "--output",
                                help="Folder for one log per run (<run id>.mcap), sweep.json and the results."),
    workers: int = typer.Option(
        1, "--workers",
        help="Runs at once: 1 records them one after another in this process; more starts a local Ray with "
             "that many workers. The logs are the same either way.",
    ),
    resume: bool = typer.Option(False, "--resume",
                                help="Keep the complete logs already in the folder (same header) and record only the missing runs."),
    force: bool = typer.Option(False, "--force",
                               help="Record everything again in a folder that holds an earlier benchmark (its logs and results are deleted first)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Compare learning agents on an episodic task: every agent × every seed is one recording (real
    MuJoCo, one log each in the output folder), scored by time on task (the share of the checks, one a
    second, at which the task holds). Writes summary.json (per agent: AUC, final time on task, seeds
    reaching 0.85, episodes to 80%, time to first success, each with a 95% bootstrap interval, and the
    difference from 'control' paired by seed), summary.md (the same as a table) and curves.png (time on
    task per simulated minute). A folder that is not empty needs --resume or --force.

    Example: mhbp benchmark learning --tier smoke --agents oracle,random-walk -o out/bench"""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.benchmark.agents import AGENTS, RL_AGENTS
    from mhbp.benchmark.learning import headline, run_benchmark
    from mhbp.benchmark.plan import check_folder, parse_agents, plan_benchmark

    check_folder(output, resume=resume, force=force)
    names = parse_agents(agents) if agents is not None else tuple(a for a in AGENTS if a not in RL_AGENTS)
    plan = plan_benchmark(task, names, seeds, minutes, tier)
    typer.echo(f"benchmark {plan.task}: {len(plan.agents)} agent(s) × {len(plan.seeds)} seed(s) = {len(plan.sweep.tasks)} run(s)"
               f" of {plan.minutes:g} simulated minutes")
    result = run_benchmark(plan, output, workers=workers, resume=resume, force=force, progress=not quiet, echo=typer.echo)
    for summary in result.summaries.values():
        typer.echo("  " + headline(summary))
    typer.echo(f"benchmark: {len(plan.sweep.tasks)} run(s) in {result.wall_seconds:.1f} s wall "
               f"({len(result.sweep.reused)} kept from an earlier run); wrote " + ", ".join(p.name for p in result.files)
               + f" in {result.out_dir}/")


benchmark_app.command("learning")(learning_command)


def register(app: typer.Typer) -> None:
    """Add the ``benchmark`` group to the root app."""
    app.add_typer(benchmark_app, name="benchmark")
