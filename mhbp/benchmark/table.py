"""``summary.md`` of a learning benchmark: the per-agent table a person reads, and what each column means."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mhbp.benchmark import stats
from mhbp.report.aggregate import Estimate

COLUMNS = (
    "agent", "seeds", "AUC [95% CI]", "final [95% CI]", "seeds final ≥ 0.85", "episodes to 80% (median)",
    "first success (s)", "reset → success (s)", "AUC − control [95% CI]",
)


def _ci(e: Estimate | None, digits: int = 3) -> str:
    if e is None or e.mean is None:
        return "–"
    return f"{e.mean:.{digits}f} [{e.low:.{digits}f}, {e.high:.{digits}f}]"


def _signed(e: Estimate | None) -> str:
    if e is None or e.mean is None:
        return "–"
    return f"{e.mean:+.3f} [{e.low:+.3f}, {e.high:+.3f}]"


def _episodes(summary: stats.AgentSummary) -> str:
    reached = sum(e is not None for e in summary.episodes_to_80)
    median = summary.episodes_to_80_median
    return f"{'never' if median is None else f'{median:g}'} ({reached}/{len(summary.episodes_to_80)} reached)"


def row(summary: stats.AgentSummary) -> list[str]:
    vs = summary.vs_control["auc"] if summary.vs_control is not None and summary.name != stats.CONTROL else None
    return [
        summary.name, str(len(summary.seeds)), _ci(summary.auc), _ci(summary.final),
        f"{summary.seeds_final_at_least_085}/{len(summary.seeds)}", _episodes(summary),
        _ci(summary.first_success, 1), _ci(summary.reset_to_success, 1), _signed(vs),
    ]


def _cell(p: stats.Paired | None, measure: str) -> str:
    if p is None:
        return "·"
    e = getattr(p, measure)
    if e.mean is None:
        return "–"
    higher = p.auc_higher if measure == "auc" else p.final_higher
    text = f"{e.mean:+.3f} [{e.low:+.3f}, {e.high:+.3f}] {higher}/{e.n}"
    return f"**{text}**" if e.low > 1e-12 or e.high < -1e-12 else text


def paired_tables(summaries: Mapping[str, stats.AgentSummary]) -> list[str]:
    """The paired differences of every agent against every other, AUC then final, as markdown lines."""
    names = list(summaries)
    lines = [
        "## Paired differences by seed",
        "",
        "Each cell: the row's agent minus the column's, the mean over the seeds both ran with its 95% bootstrap"
        " interval, and on how many of those seeds the row was higher; **bold** when the interval leaves out 0"
        " (`summary.json`: `agents.<row>.vs.<column>`).",
        "",
    ]
    for measure, title in (("auc", "AUC"), ("final", "final")):
        lines += [f"### {title}", "", "| row − column | " + " | ".join(names) + " |",
                  "|" + "|".join("---" for _ in range(len(names) + 1)) + "|"]
        for row_name in names:
            vs = summaries[row_name].vs
            cells = [_cell(vs.get(col) if col != row_name else None, measure) for col in names]
            lines.append(f"| {row_name} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def summary_markdown(plan: Any, summaries: Mapping[str, stats.AgentSummary]) -> str:
    """The whole ``summary.md`` (``plan``: a :class:`~mhbp.benchmark.plan.BenchmarkPlan`)."""
    seeds = ", ".join(map(str, plan.seeds))
    tier_text = f"tier `{plan.tier}`" + (", its seeds or length overridden" if plan.tier_overridden else "")
    lines = [
        f"# Learning benchmark: {plan.task}",
        "",
        f"{len(plan.agents)} agent(s) × {len(plan.seeds)} seed(s) ({seeds}) × {plan.minutes:g} simulated minutes"
        f" ({tier_text}); every figure is the mean over seeds with a 95% percentile bootstrap interval"
        f" ({stats.RESAMPLES:,} resamples, seeded).",
        "",
        "| " + " | ".join(COLUMNS) + " |",
        "|" + "|".join("---" for _ in COLUMNS) + "|",
        *("| " + " | ".join(row(s)) + " |" for s in summaries.values()),
        "",
        "![time on task per simulated minute](curves.png)",
        "",
        "## What the columns mean",
        "",
        "- **time on task**: the share of an episode's checks (one a second) at which the task held;"
        " only complete episodes count.",
        "- **AUC**: the area under the time-on-task curve per simulated minute divided by its length"
        " (the mean over minutes, 0–1).",
        f"- **final**: the mean time on task of the last {stats.FINAL_EPISODES} episodes (all of them in a shorter run).",
        f"- **seeds final ≥ 0.85**: how many seeds reach a final time on task of at least {stats.GOOD_FINAL}.",
        f"- **episodes to 80%**: the first episode at which the mean time on task of it and the {stats.WINDOW - 1}"
        f" before reaches {stats.TARGET:g} (so at least {stats.WINDOW}); the median over seeds, a seed that never"
        " reached it counting as never.",
        "- **first success**: simulated seconds from the run's start to the first check at which the task held"
        " (over the seeds that had one).",
        f"- **reset → success**: over the last {stats.FINAL_EPISODES} episodes, the mean seconds from an episode's"
        " reset to its first held check, an episode without one counting as its whole length.",
        f"- **AUC − control**: the agent's AUC minus `{stats.CONTROL}`'s, paired by seed (same seed, same poses),"
        f" when `{stats.CONTROL}` ran.",
        "",
        *(paired_tables(summaries) if len(summaries) > 1 else []),
    ]
    return "\n".join(lines)
