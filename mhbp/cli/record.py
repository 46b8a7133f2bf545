"""``mhbp record``: run an experiment into an MCAP log (and, live, into the Neo4j graph)."""

from __future__ import annotations

import math
import signal
from pathlib import Path
from typing import Any

import typer

from mhbp.cli._errors import one_line_errors


def register(app: typer.Typer) -> None:
    """Add ``record`` to the root app."""
    app.command("record")(record_command)


@one_line_errors
def record_command(
    target: str = typer.Argument(
        ..., metavar="CONFIG|EXPERIMENT",
        help="An experiment name (baseline, experiment-01 … experiment-11; see 'mhbp experiments') or the path of a TOML config.",
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the run's random streams (0 to 2**63 - 1); the same seed gives a byte-identical log."),
    sim_seconds: float = typer.Option(None, "--sim-seconds", help="Simulated seconds to run (default: the config's run.sim_seconds)."),
    tutor: str = typer.Option(
        None, "--tutor",
        help="Who gives rewards: 'scripted' (seeded, rewards the config's tutor.task), 'human' (you, with 'mhbp tutor reward') or 'none'. Default: the config's tutor.kind.",
    ),
    body: str = typer.Option(None, "--body", help="The body: 'atlas' (shipped) or the path of another MJCF .xml file."),
    output: Path = typer.Option(
        None, "-o", "--output",
        help="Log file to write (default: ./<run id>.mcap), in an existing folder. Written as LOG.partial (locked: a second "
             "recording into the same file is refused) and renamed when the run ends. An existing log is kept unless --force.",
    ),
    force: bool = typer.Option(
        False, "--force",
        help="Replace an existing log at -o (once the new one is complete), or record over the LOG.partial a killed recording left.",
    ),
    realtime: bool = typer.Option(False, "--realtime", help="Pace the simulation to the wall clock, so a person can follow (and tutor) it."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar; print only the summary."),
    sets: list[str] = typer.Option(
        None, "--set", metavar="KEY=VALUE",
        help="Change one config key (section.key, as in the TOML files), e.g. --set decision.max_hops=4. Repeatable.",
    ),
    run_id: str = typer.Option(
        None, "--run-id",
        help="Name of the run in the log and the graph (default: <experiment>-s<seed>-<hash of the config>). A graph already stored under it is replaced (with --graph live or after).",
    ),
    foxglove: bool = typer.Option(
        False, "--foxglove",
        help="Serve a live Foxglove view of the run (body in 3D, rewards, decisions, log) on ws://127.0.0.1:PORT; the log's bytes do not change. Use with --realtime to watch (and tutor) at the speed of life.",
    ),
    foxglove_port: int = typer.Option(8765, "--foxglove-port", help="Port of the live Foxglove view (0 picks a free port)."),
    memory: str = typer.Option(
        None, "--memory",
        help="Where the engines read their memory: 'inproc' (in-process, fast, the default) or 'neo4j' (query the live graph). "
             "Both give the same log. Default: the config's decision.memory.",
    ),
    graph: str = typer.Option(
        "live", "--graph", metavar="live|after|none",
        help="When the Neo4j graph is built: 'live' (during the run, behind the log, in a background thread), "
             "'after' (from the finished log, once the run ends) or 'none' (later, with 'mhbp project LOG'; "
             "no Neo4j is needed, and a graph already stored under the run id is left as it is).",
    ),
) -> None:
    """Run an experiment: the agent babbles, brainstorms, decides and is rewarded while every event
    goes to an MCAP log and (see --graph) into the Neo4j graph. Ctrl-C ends the run cleanly (the log is complete).
    With --graph none and the in-process memory (the default) no Neo4j server is needed."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.paths import FOXGLOVE_LAYOUT
    from mhbp.run.record import record, resolve_config

    config = resolve_config(target, sim_seconds=sim_seconds, tutor=tutor, body=body, memory=memory)
    if sets:
        # deferred: command body; 'mhbp --help' stays fast
        from mhbp.config import overrides

        config = overrides.apply(config, [(k, v[0]) for k, v in overrides.parse_sets(sets, many=False)])
    total = config.run.sim_seconds
    live = _live_view(config, foxglove_port) if foxglove else None
    progress, on_step, on_start = _progress(total, quiet)
    try:
        if live is not None:
            typer.echo(f"foxglove: live view on {live.url} (Foxglove: Open connection → Foxglove WebSocket; layout {FOXGLOVE_LAYOUT})")
        with progress if progress is not None else _Null():
            result = record(config, seed, out=output, realtime=realtime, on_step=on_step, on_start=on_start, run_id=run_id,
                            observers=[live] if live is not None else (), graph=graph, force=force)
            if on_step is not None:
                on_step(result.stats, final=True)
    finally:
        if live is not None:
            live.close()
    _summary(result)
    if not result.completed:
        raise typer.Exit(128 + (result.stop_signal or signal.SIGINT))  # 130 Ctrl-C, 143 SIGTERM, 129 SIGHUP


def _live_view(config: Any, port: int) -> Any:
    """The live Foxglove view of a run of ``config``'s body (started before the run, so a viewer can connect first)."""
    # deferred: command body; 'mhbp --help' stays fast
    from mhbp.body import load_body
    from mhbp.view.live import LiveView

    return LiveView(load_body(config.body.path).model, port=port)


def _progress(total: float, quiet: bool) -> tuple[Any, Any, Any]:
    if quiet:
        return None, None, None
    # deferred: command body; 'mhbp --help' stays fast
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    progress = Progress(
        TextColumn("[bold]recording"),
        BarColumn(),
        TextColumn("{task.fields[sim]:>7.1f}/{task.total:.0f} s sim"),
        TextColumn("decisions {task.fields[decisions]}/{task.fields[cycles]}"),
        TextColumn("rewards {task.fields[rewards]}"),
        TimeElapsedColumn(),
        transient=False,
    )
    task = progress.add_task("record", total=total, sim=0.0, decisions=0, cycles=0, rewards=0)
    last = [-1.0]

    def on_step(stats: Any, final: bool = False) -> None:
        sim = stats.sim_ns / 1e9
        if final or sim - last[0] >= 0.5:
            last[0] = sim
            progress.update(task, completed=min(sim, total), sim=sim, decisions=stats.decisions_taken, cycles=stats.cycles, rewards=stats.rewards)

    def on_start(header: Any, partial: Path) -> None:
        progress.console.print(f"run {header.run_id}: writing {partial}")
        if header.config.get("tutor", {}).get("kind") == "human":
            progress.console.print("tutor: send rewards with 'mhbp tutor reward +10 [--note …]'")

    return progress, on_step, on_start


class _Null:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


def _summary(result: Any) -> None:
    s = result.stats
    feedback = ", ".join(f"{k} {v}" for k, v in sorted(s.feedback_by_source.items())) or "none"
    actions = ", ".join(f"{k} {v}" for k, v in sorted(s.actions_by_engine.items())) or "none"
    fallbacks = ", ".join(f"{k} {v}" for k, v in sorted(s.outcomes.items()) if k != "decide") or "none"
    rtf = result.realtime_factor
    lines = [
        f"log      {result.path} ({s.ended})",
        f"run      {result.header.run_id}",
        f"time     {s.sim_ns / 1e9:.1f} s simulated in {result.wall_seconds:.1f} s wall "
        f"(real-time factor {rtf:.2f}{'' if math.isfinite(rtf) else ''}; {_graph_line(result)})",
        f"events   {s.events}",
        f"actions  {actions}; {s.micro_actions} micro-actions",
        f"cycles   {s.cycles}: decisions taken {s.decisions_taken}, fallbacks {s.fallbacks} ({fallbacks}); "
        f"plan steps {s.plan_steps_done}, drifts {s.drifts}",
        f"feedback {s.rewards} ({feedback}); sum {s.reward_sum:+.2f}; pain {s.pain} clipped moves",
    ]
    if s.rejected_inputs:
        lines.append(f"rejected {s.rejected_inputs} tutor message(s)")
    typer.echo("\n".join(lines))


def _graph_line(result: Any) -> str:
    if result.graph == "live":
        return f"{result.flush_seconds:.1f} s waiting for the live graph"
    if result.graph == "after":
        return f"graph projected after the run in {result.graph_seconds:.1f} s"
    return "no graph: project it with 'mhbp project LOG'"
