"""The learning benchmark's statistics: from each run's per-episode scores to per-agent figures
with seeded bootstrap confidence intervals (pure: no log, no body, no file).

Per run (one agent, one seed), from its complete episodes (:class:`Scored`, e.g.
``mhbp.tasks.measure.EpisodeScore``):

- **curve**: time on task per simulated minute, i.e. the checks that held over the checks made
  in the episodes that *started* in that minute (NaN for a minute where none started);
- **auc**: the area under that curve divided by its length, i.e. the mean over minutes (0–1;
  1 = the task held at every check of the run);
- **final**: mean time on task of the last :data:`FINAL_EPISODES` episodes (all of them in a
  shorter run);
- **episodes_to_80**: the first episode *k* (counted from 1) at which the mean time on task of
  episodes *k*-4 … *k* (a window of :data:`WINDOW`) reaches :data:`TARGET`; None if never (so
  it is at least 5);
- **first_success_s**: simulated seconds from the run's start to the first check that held;
- **reset_to_success_s**: over the same final episodes, the mean seconds from an episode's reset
  to its first held check, an episode without one counting as its whole length.

Per agent: the mean over seeds of each with a 95% percentile bootstrap interval (10,000
resamples), each from its own generator keyed by (agent, measure) so adding an agent changes no
other agent's interval; and against every other agent (``vs``; ``vs_control`` is the one against
``control``), the paired difference by seed of ``auc`` and ``final`` (the agent's seed *s* minus
the other's seed *s*, over the seeds both ran) with its bootstrap interval (a generator per
(agent, other, measure)) and on how many of those seeds the agent was higher.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from mhbp.report.aggregate import Estimate, bootstrap_curve, bootstrap_mean, stream

FINAL_EPISODES = 15
WINDOW = 5
TARGET = 0.8
GOOD_FINAL = 0.85
"""A seed whose final time on task is at least this counts in ``seeds_final_at_least_085``."""
RESAMPLES = 10_000
BOOTSTRAP_SEED = 0
CONTROL = "control"
MINUTE_NS = 60_000_000_000


class Scored(Protocol):
    """One complete episode's score (``mhbp.tasks.measure.EpisodeScore`` has this shape)."""

    episode: int
    start_ns: int
    checks: int
    held: int
    first_success_s: float | None
    """Seconds from the episode's start to its first check that held, None if none did."""


def _ratio(held: int, checks: int) -> float:
    return held / checks if checks else math.nan


def minute_curve(scores: Sequence[Scored], minutes: int) -> np.ndarray:
    """Time on task per simulated minute ``0 … minutes-1`` (NaN where no episode started)."""
    held = np.zeros(minutes)
    checks = np.zeros(minutes)
    for s in scores:
        m = int(s.start_ns // MINUTE_NS)
        if 0 <= m < minutes:
            held[m] += s.held
            checks[m] += s.checks
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(checks > 0, held / np.where(checks > 0, checks, 1), np.nan)


def area(curve: np.ndarray) -> float:
    """The area under a per-minute curve over its length (the mean of its defined minutes; NaN if none)."""
    finite = curve[~np.isnan(curve)]
    return float(finite.mean()) if len(finite) else math.nan


def final_time_on_task(scores: Sequence[Scored], last: int = FINAL_EPISODES) -> float:
    """Mean time on task of the last ``last`` episodes (NaN without episodes)."""
    tail = list(scores)[-last:]
    return float(np.mean([_ratio(s.held, s.checks) for s in tail])) if tail else math.nan


def episodes_to(scores: Sequence[Scored], target: float = TARGET, window: int = WINDOW) -> int | None:
    """The first episode (1-based) where the mean of it and the ``window - 1`` before reaches ``target``."""
    values = np.array([_ratio(s.held, s.checks) for s in scores], dtype=float)
    if len(values) < window:
        return None
    rolling = np.convolve(values, np.ones(window) / window, mode="valid")
    hits = np.flatnonzero(rolling >= target - 1e-12)
    return int(hits[0]) + window if len(hits) else None


def first_success(scores: Sequence[Scored]) -> float | None:
    """Seconds from the run's start to the first check that held (None if none did)."""
    for s in scores:
        if s.first_success_s is not None:
            return s.start_ns / 1e9 + float(s.first_success_s)
    return None


def reset_to_success(scores: Sequence[Scored], episode_seconds: float, last: int = FINAL_EPISODES) -> float:
    """Mean seconds from reset to the first held check over the last ``last`` episodes (a miss = ``episode_seconds``)."""
    tail = list(scores)[-last:]
    if not tail:
        return math.nan
    return float(np.mean([episode_seconds if s.first_success_s is None else float(s.first_success_s) for s in tail]))


@dataclass(frozen=True)
class SeedResult:
    """The figures of one run."""

    agent: str
    seed: int
    curve: np.ndarray
    """Time on task per simulated minute."""
    episodes: int
    auc: float
    final: float
    episodes_to_80: int | None
    first_success_s: float | None
    reset_to_success_s: float


def seed_result(agent: str, seed: int, scores: Iterable[Scored], *, minutes: int, episode_seconds: float) -> SeedResult:
    """Every per-run figure of ``scores`` (complete episodes, in order) over ``minutes`` simulated minutes."""
    scores = sorted(scores, key=lambda s: (s.start_ns, s.episode))
    curve = minute_curve(scores, minutes)
    return SeedResult(
        agent=agent, seed=seed, curve=curve, episodes=len(scores), auc=area(curve),
        final=final_time_on_task(scores), episodes_to_80=episodes_to(scores),
        first_success_s=first_success(scores), reset_to_success_s=reset_to_success(scores, episode_seconds),
    )


@dataclass(frozen=True)
class Paired:
    """One agent minus another, paired by seed, over the seeds both ran."""

    other: str
    auc: Estimate
    final: Estimate
    auc_higher: int
    """Seeds on which the agent's AUC was higher than the other's."""
    final_higher: int


@dataclass
class AgentSummary:
    """An agent's figures over its seeds."""

    name: str
    seeds: list[int]
    auc: Estimate
    final: Estimate
    reset_to_success: Estimate
    first_success: Estimate
    """Over the seeds that succeeded at all."""
    seeds_final_at_least_085: int
    episodes_to_80: list[int | None]
    curve: tuple[np.ndarray, np.ndarray, np.ndarray]
    """Mean, low and high of the per-minute curve over seeds (minutes where every seed is defined)."""
    per_seed: list[SeedResult] = field(default_factory=list)
    vs: dict[str, Paired] = field(default_factory=dict)
    """Other agent → the paired differences by seed against it (``control`` also against itself)."""

    @property
    def vs_control(self) -> dict[str, Estimate] | None:
        """``auc`` and ``final``: the paired differences by seed against ``control`` (None if it did not run)."""
        paired = self.vs.get(CONTROL)
        return None if paired is None else {"auc": paired.auc, "final": paired.final}

    @property
    def episodes_to_80_median(self) -> float | None:
        """Median over seeds, a seed that never reached 80% counting as never (None if half or more never did)."""
        ranked = sorted(math.inf if e is None else float(e) for e in self.episodes_to_80)
        if not ranked:
            return None
        mid = len(ranked) // 2
        value = ranked[mid] if len(ranked) % 2 else (ranked[mid - 1] + ranked[mid]) / 2
        return None if math.isinf(value) else value


def _values(results: Sequence[SeedResult], name: str) -> np.ndarray:
    return np.array([math.nan if getattr(r, name) is None else float(getattr(r, name)) for r in results], dtype=float)


def _estimate(values: np.ndarray, agent: str, measure: str, seed: int, resamples: int) -> Estimate:
    return bootstrap_mean(values, stream(seed, "benchmark", agent, measure), resamples=resamples)


def _diffs(agent: Sequence[SeedResult], other: Sequence[SeedResult], measure: str) -> np.ndarray:
    theirs = {r.seed: getattr(r, measure) for r in other}
    return np.array([float(getattr(r, measure)) - float(theirs[r.seed]) for r in agent if r.seed in theirs], dtype=float)


def paired_difference(
    agent: Sequence[SeedResult], control: Sequence[SeedResult], measure: str, *, name: str,
    other: str = CONTROL, seed: int = BOOTSTRAP_SEED, resamples: int = RESAMPLES,
) -> Estimate:
    """Mean over the seeds both ran of ``agent[s] - control[s]`` for ``measure`` (``control``: the
    runs of agent ``other``), with its bootstrap interval."""
    return bootstrap_mean(_diffs(agent, control, measure), stream(seed, "benchmark", name, other, measure, "paired"),
                          resamples=resamples)


def paired(agent: AgentSummary, other: AgentSummary, *, seed: int = BOOTSTRAP_SEED, resamples: int = RESAMPLES) -> Paired:
    """``agent`` minus ``other`` by seed: AUC and final with their intervals, and the seeds ``agent`` was higher on."""
    est = {m: paired_difference(agent.per_seed, other.per_seed, m, name=agent.name, other=other.name, seed=seed,
                                resamples=resamples) for m in ("auc", "final")}
    higher = {m: int(np.sum(_diffs(agent.per_seed, other.per_seed, m) > 1e-12)) for m in ("auc", "final")}
    return Paired(other=other.name, auc=est["auc"], final=est["final"], auc_higher=higher["auc"], final_higher=higher["final"])


def summarise(
    results: Iterable[SeedResult], *, control: str = CONTROL, seed: int = BOOTSTRAP_SEED, resamples: int = RESAMPLES,
) -> dict[str, AgentSummary]:
    """Per agent (in the order first seen), its figures over seeds; ``vs_control`` when ``control`` ran."""
    by_agent: dict[str, list[SeedResult]] = {}
    for r in results:
        by_agent.setdefault(r.agent, []).append(r)
    out: dict[str, AgentSummary] = {}
    for name, runs in by_agent.items():
        runs = sorted(runs, key=lambda r: r.seed)
        seeds = [r.seed for r in runs]
        if len(set(seeds)) != len(seeds):
            raise ValueError(f"agent {name!r} has seed {next(s for s in seeds if seeds.count(s) > 1)} twice")
        width = min(len(r.curve) for r in runs)
        matrix = np.vstack([r.curve[:width] for r in runs])
        defined = ~np.isnan(matrix).any(axis=0)
        mean, low, high = (np.full(width, np.nan) for _ in range(3))
        if defined.any():
            m, lo, hi = bootstrap_curve(matrix[:, defined], stream(seed, "benchmark", name, "curve"), resamples=resamples)
            mean[defined], low[defined], high[defined] = m, lo, hi
        finals = _values(runs, "final")
        out[name] = AgentSummary(
            name=name, seeds=seeds,
            auc=_estimate(_values(runs, "auc"), name, "auc", seed, resamples),
            final=_estimate(finals, name, "final", seed, resamples),
            reset_to_success=_estimate(_values(runs, "reset_to_success_s"), name, "reset_to_success_s", seed, resamples),
            first_success=_estimate(_values(runs, "first_success_s"), name, "first_success_s", seed, resamples),
            seeds_final_at_least_085=int(np.sum(finals >= GOOD_FINAL - 1e-12)),
            episodes_to_80=[r.episodes_to_80 for r in runs],
            curve=(mean, low, high), per_seed=runs,
        )
    for name, summary in out.items():  # control against itself too (0: the column a table shows for it)
        summary.vs = {other: paired(summary, out[other], seed=seed, resamples=resamples)
                      for other in out if other != name or other == control}
    return out


def _num(x: float | None, digits: int = 4) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else round(float(x), digits)


def _ci(e: Estimate) -> list[float | None]:
    return [_num(e.low), _num(e.high)]


def to_json(summary: AgentSummary) -> dict[str, Any]:
    """An agent's entry of ``summary.json`` (plain, rounded to 4 decimals, NaN as null)."""
    doc: dict[str, Any] = {
        "seeds": summary.seeds,
        "auc": _num(summary.auc.mean), "auc_ci": _ci(summary.auc),
        "final": _num(summary.final.mean), "final_ci": _ci(summary.final),
        "seeds_final_at_least_085": summary.seeds_final_at_least_085,
        "episodes_to_80": _num(summary.episodes_to_80_median, 1),
        "episodes_to_80_per_seed": summary.episodes_to_80,
        "first_success_s": _num(summary.first_success.mean, 3), "first_success_s_ci": _ci(summary.first_success),
        "reset_to_success_s": _num(summary.reset_to_success.mean, 3), "reset_to_success_s_ci": _ci(summary.reset_to_success),
        "per_seed": {
            str(r.seed): {"episodes": r.episodes, "auc": _num(r.auc), "final": _num(r.final), "episodes_to_80": r.episodes_to_80,
                          "first_success_s": _num(r.first_success_s, 3), "reset_to_success_s": _num(r.reset_to_success_s, 3)}
            for r in summary.per_seed
        },
        "curve": {"mean": [_num(v) for v in summary.curve[0]], "low": [_num(v) for v in summary.curve[1]],
                  "high": [_num(v) for v in summary.curve[2]]},
    }
    if summary.vs_control is not None:
        auc, final = summary.vs_control["auc"], summary.vs_control["final"]
        doc["vs_control"] = {"seeds": auc.n, "auc_diff": _num(auc.mean), "auc_diff_ci": _ci(auc),
                             "final_diff": _num(final.mean), "final_diff_ci": _ci(final)}
    doc["vs"] = {other: {"seeds": p.auc.n, "auc_diff": _num(p.auc.mean), "auc_diff_ci": _ci(p.auc),
                         "auc_higher_seeds": p.auc_higher, "final_diff": _num(p.final.mean), "final_diff_ci": _ci(p.final),
                         "final_higher_seeds": p.final_higher}
                 for other, p in summary.vs.items() if other != summary.name}
    return doc


def summary_json(summaries: Mapping[str, AgentSummary], **context: Any) -> dict[str, Any]:
    """The whole ``summary.json``: ``context`` (task, minutes …), the definitions, and ``agents``."""
    return {
        **context,
        "definitions": {
            "final_episodes": FINAL_EPISODES, "window": WINDOW, "target": TARGET, "good_final": GOOD_FINAL,
            "resamples": RESAMPLES, "level": 0.95, "bootstrap_seed": BOOTSTRAP_SEED, "control": CONTROL,
        },
        "agents": {name: to_json(s) for name, s in summaries.items()},
    }
