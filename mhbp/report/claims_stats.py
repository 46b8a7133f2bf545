"""The share of seeds on which a claim holds, with an exact 95% interval (pure arithmetic).

The interval is Clopper–Pearson's: the set of true shares ``p`` for which the observed count is
not in either 2.5% tail of Binomial(n, p). It is exact (its coverage is at least 95% at every
``p``, where Wilson's dips below at some ``p`` for small ``n``) and conservative; at 10 seeds a
bootstrap of a proportion is worse still (all 10 holding gives the degenerate interval [1, 1]).
Its bounds are roots of binomial tails, found by bisection on the finite sums, so no statistics
library is needed and the figures are the same on every machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

CONFIDENCE = 0.95
METHOD = "Clopper-Pearson (exact binomial), 95%"
"""What the interval is, as ``claims.json`` and ``claims.md`` say it."""
_BISECTIONS = 200
"""Halvings of [0, 1]: far below a float's resolution (the bounds are exact to the last bit that matters)."""


def _binom_cdf(k: int, n: int, p: float) -> float:
    """P(X <= k) for X ~ Binomial(n, p)."""
    if k < 0:
        return 0.0
    if k >= n:
        return 1.0
    return math.fsum(math.comb(n, i) * p**i * (1.0 - p) ** (n - i) for i in range(k + 1))


def _root(f, target: float, increasing: bool) -> float:  # noqa: ANN001 - a monotone function of p
    """The ``p`` in [0, 1] where the monotone ``f(p)`` crosses ``target``."""
    lo, hi = 0.0, 1.0
    for _ in range(_BISECTIONS):
        mid = (lo + hi) / 2.0
        if (f(mid) < target) == increasing:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return (lo + hi) / 2.0


def clopper_pearson(held: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The exact two-sided interval for a share of ``held`` successes in ``n`` trials."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n = {n!r} must be a whole number >= 1")
    if isinstance(held, bool) or not isinstance(held, int) or not 0 <= held <= n:
        raise ValueError(f"held = {held!r} must be a whole number in 0..{n}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence!r} must be between 0 and 1")
    tail = (1.0 - confidence) / 2.0
    # lower: P(X >= held | p) = tail, and P(X >= held) = 1 - cdf(held - 1) grows with p
    low = 0.0 if held == 0 else _root(lambda p: 1.0 - _binom_cdf(held - 1, n, p), tail, increasing=True)
    # upper: P(X <= held | p) = tail, and cdf(held) falls as p grows
    high = 1.0 if held == n else _root(lambda p: _binom_cdf(held, n, p), tail, increasing=False)
    return low, high


@dataclass(frozen=True)
class Share:
    """How many of ``n`` seeds showed the claim, the share and its interval."""

    held: int
    n: int
    low: float
    high: float

    @property
    def share(self) -> float:
        return self.held / self.n

    def text(self) -> str:
        """``9/10 (0.90, 95% CI 0.55–1.00)``."""
        return f"{self.held}/{self.n} ({self.share:.2f}, 95% CI {self.low:.2f}–{self.high:.2f})"


def share_of(verdicts: list[bool] | tuple[bool, ...]) -> Share:
    """The :class:`Share` of a list of per-seed verdicts (True = the claim held)."""
    if not verdicts:
        raise ValueError("no verdicts: a share needs at least one seed")
    held = sum(1 for v in verdicts if v)
    low, high = clopper_pearson(held, len(verdicts))
    return Share(held=held, n=len(verdicts), low=low, high=high)
