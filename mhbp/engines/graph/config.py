"""``[engines.graph]``: the settings of the graph engine."""

from __future__ import annotations

from dataclasses import dataclass

from mhbp.config.fields import ranged


@dataclass(frozen=True)
class GraphConfig:
    """``[engines.graph]`` (every key optional)."""

    channels: tuple[str, ...] = ()
    """Perception names a State is made of; empty = the right-arm motors it moves
    (``micro_actions.out_motors`` ∩ ``in_motors``, else every motor)."""
    extra_channels: tuple[str, ...] = ("Target.x", "Target.y", "Target.z")
    """Further perception names (not motors) that are part of a State when perceived (the reach
    task's target); the goal state is then chosen among those that agree with their readings."""
    radius: float = ranged(0.6, 0.0, 100.0, low_open=True)
    """Merged states: a reading joins a cluster whose centre is within this many channel scales
    (normalised Chebyshev distance)."""
    scale_floor: float = ranged(0.05, 0.0, 1e6, low_open=True)
    """The smallest per-channel scale (the running standard deviation is floored at it)."""
    gamma: float = ranged(0.9, 0.0, 0.999)
    """Discount of the value backup, per decision."""
    sweep_budget: int = ranged(200, 1, 1_000_000)
    """Clusters backed up per tick by prioritised sweeping."""
    epsilon_start: float = ranged(0.3, 0.0, 1.0)
    epsilon_floor: float = ranged(0.05, 0.0, 1.0)
    """ε never falls below this: exploration never stops entirely."""
    epsilon_decay: float = ranged(0.995, 0.0, 1.0)
    """ε is multiplied by this after each decision (down to the floor)."""
    step: float = ranged(0.8, 0.0, 10.0, low_open=True)
    """Radians of an exploring relative move (function_0007 by ±step)."""
    approach_step: float = ranged(3.0, 0.0, 10.0, low_open=True)
    """Largest radians an approximation move takes towards the best-rewarded state."""
    goal_pseudo_count: float = ranged(5.0, 0.0, 1e6)
    """The goal of the approximation actions is the merged state with the best mean reward on
    arrival, counting this many unrewarded arrivals more (a state rewarded often beats one rewarded once)."""
    approach_joints: int = ranged(6, 1, 64)
    """Joints an approximation action moves (the farthest from the goal state first)."""
    prediction_weight: float = ranged(0.0, 0.0, 1e6)
    """How many visits the predicted outcome of a macro-action (the merged state its moves lead to
    in perception space) counts for against what it did in the current state; 0: the prediction
    values only the macro-actions never tried in the current state (measured best: a blend lets a
    state's own value, through the prediction of staying put, outbid what worked there)."""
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
    world moved the arm: the next macro-action looks at every channel."""
