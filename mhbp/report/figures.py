"""Per-run figures of ``mhbp report``: pure computation over a run's tables (polars)."""

from __future__ import annotations

from dataclasses import dataclass, field

import polars as pl

from mhbp.config.model import RunConfig

OUTCOMES = ("decide", "brainstorm", "babble", "perceive", "nothing", "drift")
"""Decision outcomes in the order the report shows them."""


@dataclass
class RunTables:
    """The slices of one run's tables the report needs, in canonical columns.

    decisions: ``t_ns`` (i64), ``cycle`` (i64), ``outcome`` (str), ``best_value`` (f64, null when
    no candidate), ``n_similar`` (i64), ``n_candidates`` (i64).
    feedback: ``t_ns``, ``value`` (f64), ``source`` (str).
    micro: ``t_ns``, ``pain`` (bool).
    """

    run_id: str
    experiment: str
    seed: int
    config: RunConfig
    decisions: pl.DataFrame
    feedback: pl.DataFrame
    micro: pl.DataFrame
    end_ns: int = 0
    """Simulation time of the last event."""
    source: str = ""
    """Where the run came from (log or tables path), for the report's footnotes."""
    log_status: str = ""
    """For a log that is not complete (truncated): its status line; empty otherwise."""


@dataclass
class RunFigures:
    """The numbers of one run, one row of ``report.csv``."""

    experiment: str
    run_id: str
    seed: int
    sim_seconds: float
    cycles: int
    outcomes: dict[str, int] = field(default_factory=dict)
    similar_mean: float | None = None
    similar_max: int | None = None
    cycles_with_similar: int = 0
    best_max: float | None = None
    best_mean: float | None = None
    cycles_with_paths: int = 0
    rewards_count: int = 0
    rewards_sum: float = 0.0
    pain_recorded: int = 0
    pain_felt: int = 0
    cost_of_doing_nothing: float = -1.0
    threshold: float = 1.0
    """The value a path had to beat (``decision.threshold_reading`` of the cost of doing nothing)."""
    thesis_result: str = ""

    def row(self) -> dict[str, object]:
        """Flat CSV row (stable column order)."""
        row: dict[str, object] = {
            "experiment": self.experiment,
            "run_id": self.run_id,
            "seed": self.seed,
            "sim_seconds": round(self.sim_seconds, 3),
            "cycles": self.cycles,
        }
        row.update({o: self.outcomes.get(o, 0) for o in OUTCOMES})
        row.update(
            similar_mean=_round(self.similar_mean),
            similar_max=self.similar_max,
            best_value_max=_round(self.best_max),
            best_value_mean=_round(self.best_mean),
            rewards_count=self.rewards_count,
            rewards_sum=_round(self.rewards_sum),
            pain_recorded=self.pain_recorded,
            pain_felt=self.pain_felt,
        )
        return row


def _round(value: float | None, digits: int = 4) -> float | None:
    return None if value is None else round(value, digits)


def compute(run: RunTables) -> RunFigures:
    """The figures of one run from its tables."""
    dec = run.decisions
    counts = {o: 0 for o in OUTCOMES}
    if dec.height:
        for outcome, n in dec.group_by("outcome").len().sort("outcome").iter_rows():
            counts[str(outcome)] = counts.get(str(outcome), 0) + int(n)
    similar = dec["n_similar"] if dec.height else pl.Series([], dtype=pl.Int64)
    best = dec["best_value"].drop_nulls() if dec.height else pl.Series([], dtype=pl.Float64)
    fb = run.feedback
    pain_rows = fb.filter(pl.col("source") == "pain") if fb.height else fb
    reward_rows = fb.filter(pl.col("source") != "pain") if fb.height else fb
    return RunFigures(
        experiment=run.experiment,
        run_id=run.run_id,
        seed=run.seed,
        sim_seconds=run.end_ns / 1e9,
        cycles=dec.height,
        outcomes=counts,
        similar_mean=float(similar.mean()) if len(similar) else None,  # type: ignore[arg-type]
        similar_max=int(similar.max()) if len(similar) else None,  # type: ignore[arg-type]
        cycles_with_similar=int((similar > 0).sum()) if len(similar) else 0,
        best_max=float(best.max()) if len(best) else None,  # type: ignore[arg-type]
        best_mean=float(best.mean()) if len(best) else None,  # type: ignore[arg-type]
        cycles_with_paths=len(best),
        rewards_count=reward_rows.height,
        rewards_sum=float(reward_rows["value"].sum()) if reward_rows.height else 0.0,
        pain_recorded=pain_rows.height,
        pain_felt=int(run.micro["pain"].sum()) if run.micro.height else 0,
        cost_of_doing_nothing=run.config.decision.cost_of_doing_nothing,
        threshold=_threshold(run.config.decision),
        thesis_result=run.config.thesis_result,
    )


def _threshold(decision) -> float:
    from mhbp.engines.paths import threshold  # deferred: the engines package is only needed for this figure

    return threshold(decision.cost_of_doing_nothing, decision.threshold_reading)


def _pct(part: int, whole: int) -> str:
    return f"{100.0 * part / whole:.0f}%" if whole else "0%"


def describe(fig: RunFigures) -> str:
    """One or two sentences saying what the run shows, generated from its figures."""
    if fig.cycles == 0:
        text = f"In {fig.sim_seconds:.0f} simulated seconds the Decision Engine ran no cycle."
    else:
        decided = fig.outcomes.get("decide", 0)
        others = [
            f"{verb} {fig.outcomes.get(o, 0)}"
            for o, verb in (("brainstorm", "brainstormed"), ("babble", "babbled"), ("perceive", "perceived more"),
                            ("nothing", "did nothing"), ("drift", "dropped a drifting plan"))
            if fig.outcomes.get(o, 0)
        ]
        text = (
            f"In {fig.cycles} cycles over {fig.sim_seconds:.0f} simulated seconds it decided "
            f"{decided} times ({_pct(decided, fig.cycles)})"
        )
        text += f" and otherwise {', '.join(others)}." if others else "."
        if fig.cycles_with_similar == 0:
            text += " It never found a similar past state."
        else:
            text += (
                f" It found similar past states in {fig.cycles_with_similar} cycles "
                f"(mean {fig.similar_mean:.1f}, max {fig.similar_max} per cycle)"
            )
            if fig.best_max is None:
                text += " but no path from them to a reward."
            else:
                above = "above" if fig.best_max > fig.threshold else "never above"
                text += (
                    f"; the best path value was {fig.best_max:+.2f} (mean {fig.best_mean:+.2f} over "
                    f"{fig.cycles_with_paths} cycles), {above} the decision threshold "
                    f"({fig.threshold:+g}, from the cost of doing nothing {fig.cost_of_doing_nothing:+g})."
                )
    text += (
        f" It received {fig.rewards_count} rewards (sum {fig.rewards_sum:+.2f}); it felt pain "
        f"{fig.pain_felt} times, {fig.pain_recorded} of them recorded as penalties."
    )
    return text
