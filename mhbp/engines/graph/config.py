"""``[engines.graph]``: the settings of the graph engine."""

from __future__ import annotations

from dataclasses import dataclass

from mhbp.config.fields import ranged


@dataclass(frozen=True)
class GraphConfig:
    """``[engines.graph]`` (every key optional)."""

    channels: tuple[str, ...] = ()
    """The motors it moves and perceives; empty = ``micro_actions.out_motors`` ∩ ``in_motors``,
    else every motor."""
    context_channels: tuple[str, ...] = ()
    """Perception names that tell it which goal to pursue (the reach task's ``Target.x/y/z``, a
    cue); empty = every perceived name that is not a motor of the body. A fresh reading of one is
    the world acting (an episode's reset): every motor reading becomes stale."""
    context_tolerance: float = ranged(1e-3, 0.0, 1e6)
    """Context readings within this of a known context (largest difference, in their own units) are that context."""
    radius: float = ranged(0.6, 0.0, 100.0, low_open=True)
    """Merged states: a reading joins a cluster whose centre is within this many channel scales
    (normalised Chebyshev distance)."""
    scale_floor: float = ranged(0.05, 0.0, 1e6, low_open=True)
    """The smallest per-channel scale (the running standard deviation is floored at it)."""
    gamma: float = ranged(0.9, 0.0, 0.999)
    """Discount of the value backup, per decision."""
    sweep_budget: int = ranged(50, 1, 1_000_000)
    """Clusters backed up per tick by prioritised sweeping."""
    epsilon_start: float = ranged(0.3, 0.0, 1.0)
    epsilon_floor: float = ranged(0.02, 0.0, 1.0)
    """ε never falls below this: exploration never stops entirely."""
    epsilon_decay: float = ranged(0.995, 0.0, 1.0)
    """ε is multiplied by this after each decision (down to the floor)."""
    step: float = ranged(0.3, 0.0, 10.0, low_open=True)
    """Radians of an exploring relative move (function_0007 by ±step) once a goal is known: small,
    so it samples the rewarded region around the goal (a new point there may become the goal)."""
    jump_joints: int = ranged(3, 1, 64)
    """Motors a jump moves (to uniform positions near where they are) while the context has no goal."""
    jump_reach: float = ranged(1.5, 0.0, 10.0, low_open=True)
    """Radians a jump may move a motor (farther jumps throw the free-standing body over)."""
    jump_near: float = ranged(0.5, 0.0, 1.0)
    """Chance that a jump heads for the goal of the nearest other context (the arm pose that
    reached the nearest other target) rather than anywhere."""
    jump_spread: float = ranged(0.5, 0.0, 10.0)
    """Radians of Gaussian spread around that goal."""
    approach_step: float = ranged(3.0, 0.0, 10.0, low_open=True)
    """Largest radians an approach move takes towards the goal point."""
    approach_tolerance: float = ranged(1e-3, 0.0, 10.0)
    """Radians within which a motor is at the goal point (no move)."""
    goal_pseudo_count: float = ranged(5.0, 0.0, 1e6)
    """The goal is the point with the best mean reward per arrival, counting this many unrewarded
    arrivals more (a point rewarded often beats one rewarded once)."""
    goal_patience: int = ranged(10, 1, 1_000_000)
    """A point is out of favour (no goal) after this many arrivals in a row that earned nothing,
    until a reward comes there again (5 s of holding at 0.5 s ticks: 5 checks)."""
    recover_calls: int = ranged(4, 2, 64)
    """Micro-actions of a macro-action while motor readings are stale (after a reset): moves of the
    fresh motors back to the goal first, then readings of the stale ones by priority."""
    pain_weight: float = ranged(4.0, 0.0, 1e6)
    """Reward category ``pain``: a penalty counts this many times (pain -0.5 → -2, below the cost
    of doing nothing, which is 0 here: a one-pain path never beats staying put)."""
    painless_weight: float = ranged(0.0, -1e6, 1e6)
    """Reward category ``painless`` (the +0.5 a painless move earns): not the task's reward."""
    intrinsic_weight: float = ranged(0.0, -1e6, 1e6)
    """Reward category ``intrinsic`` (e.g. the curiosity engine's)."""
    other_weight: float = ranged(1.0, -1e6, 1e6)
    """Every other reward category (``task``, ``tutor``)."""
    surprise: float = ranged(1e-3, 0.0, 1e6)
    """A reading further than this outside what the last macro-action should have given means the
    world moved the arm: every other motor reading becomes stale."""
