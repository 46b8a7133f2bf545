"""The Decision Engine (thesis 3.3.6, fig. 39; experiments 3, 4, 8, 9, 11).

Each cycle it classifies the newest perceptions into a State, finds similar past States, asks the
episode memory for bounded forward paths from them to Rewards, values every path and either plans
to replay the best path's macro-actions (when its value beats the cost of doing nothing) or falls
back as the config says. It reads only the episode memory (``mhbp.engines.memory``: in-process,
or the live graph through the ``decision_*`` queries), as typed records, and returns events; the
agent loop executes the plan and calls :meth:`DecisionEngine.drifted` after each step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mhbp.config.model import RunConfig
from mhbp.engines import paths as _paths
from mhbp.engines import similarity as _similarity
from mhbp.engines.base import EngineContext
from mhbp.engines.memory import DecisionInputs, DecisionRequest, check_kind
from mhbp.errors import ConfigError, GraphError
from projections.base import check_sequence_rel
from recorders.events import CandidatePath, DecisionMade, Event, MacroActionCreated, MicroCall, StateCreated

NOT_FOUND = "no path (policy) was found - CANNOT DECIDE based on experience"
"""The thesis's own words (figs. 43, 44, 48) for a cycle without a path to follow."""


@dataclass
class PlanStep:
    """One macro-action of a plan: the decision copy to execute and the State expected after it."""

    action_id: int
    calls: tuple[MicroCall, ...]
    expected: dict[str, float]


@dataclass
class DecisionResult:
    """What one cycle produced."""

    events: list[Event]
    """StateCreated, DecisionMade, then the MacroActionCreated copies of the plan."""
    plan: list[PlanStep] = field(default_factory=list)
    outcome: str = "nothing"


def check_config(config: RunConfig) -> None:
    """Refuse decision settings the engine cannot work with, naming the field and a fix."""
    d = config.decision
    check_sequence_rel(config.graph.sequence_rel, "run config")
    for name in ("max_hops", "max_paths", "max_similar_states", "state_perceptions"):
        value = getattr(d, name)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"decision.{name} = {value!r} must be a whole number >= 1")
    for name in ("similarity_threshold", "differ_too_much", "cluster_window_seconds"):
        value = getattr(d, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
            raise ConfigError(f"decision.{name} = {value!r} must be a number >= 0")

    check_kind(d.memory)
    if d.threshold_reading not in _paths.THRESHOLD_READINGS:
        raise ConfigError(
            f"decision.threshold_reading = {d.threshold_reading!r} is not a threshold reading",
            hint="use 'pseudocode' (pathsMaxValue = -costOfDoingNothing) or 'prose' (the cost itself)",
        )
    if isinstance(d.max_perception_name_count, bool) or not isinstance(d.max_perception_name_count, int) \
            or d.max_perception_name_count < 0:
        raise ConfigError(
            f"decision.max_perception_name_count = {d.max_perception_name_count!r} must be a whole number >= 0"
        )


class DecisionEngine:
    """mDE: one :meth:`cycle` per Decision Engine tick of the agent loop."""

    name = "decision"

    def __init__(self, ctx: EngineContext) -> None:
        check_config(ctx.config)
        if ctx.memory is None:
            raise ConfigError("the Decision Engine needs an episode memory (EngineContext.memory)")
        self.ctx = ctx
        self.memory = ctx.memory
        self.d = ctx.config.decision
        self.rel_filter = f"{ctx.config.graph.sequence_rel}>"
        self._action_count = 0
        self.threshold = _paths.threshold(self.d.cost_of_doing_nothing, self.d.threshold_reading)
        """The value a path must beat (``decision.threshold_reading`` of ``cost_of_doing_nothing``)."""

    # ------------------------------------------------------------------ the cycle

    def cycle(self, now_ns: int, cycle: int, action_ids: tuple[int, ...]) -> DecisionResult:
        """Create the State, find similar States and paths, value them, decide or fall back."""
        readings = self.memory.current_perceptions(self.d.state_perceptions)
        perception_ids, values = _similarity.current_state(readings)
        state_id = self.ctx.ids.next()
        state = StateCreated(
            t_ns=now_ns, state_id=state_id, perception_ids=perception_ids, values=values,
            action_ids=tuple(int(a) for a in action_ids),
        )
        inputs = self.memory.decision_inputs(self._request(values, _similarity.newest_ids(readings), state_id))
        self._action_count = inputs.action_count
        similar = list(inputs.similar)
        candidates, steps_of = self._candidates(inputs)
        chosen = _paths.choose(candidates, self.threshold)
        best = candidates[0].value if candidates else None

        copies: list[Event] = []
        plan: list[PlanStep] = []
        if chosen is not None:
            outcome = "decide"
            plan, copies = self._plan(now_ns, steps_of[chosen])
            reason = self._decided_reason(candidates, chosen, similar)
        else:
            outcome = self._undecided()
            reason = self._undecided_reason(candidates, best)
        decision = DecisionMade(
            t_ns=now_ns, cycle=cycle, state_id=state_id, similar_states=tuple(similar),
            candidates=tuple(candidates), chosen=chosen, best_value=best, outcome=outcome, reason=reason,
        )
        return DecisionResult(events=[state, decision, *copies], plan=plan, outcome=outcome)

    def drifted(self, expected: dict[str, float]) -> bool:
        """``differTooMuch``: a shared perception differs from the newest reading by more than allowed."""
        _, current = _similarity.current_state(self.memory.current_perceptions(self.d.state_perceptions))
        return _similarity.differs_too_much(expected, current, self.d.differ_too_much)

    def after_plan(self) -> str | None:
        """Experiment 4 (``explore_after_policy``): what to do once a plan has been replayed."""
        if not self.d.explore_after_policy:
            return None
        self._action_count = min(2, self.memory.action_count())
        return self._explore()

    # ------------------------------------------------------------------ getSimilarStates / getPathsToRewards

    def _request(self, values: dict[str, float], exclude_ids: tuple[int, ...], state_id: int) -> DecisionRequest:
        """At most ``max_similar_states * state_perceptions`` matching readings are clustered, the
        newest first, so a cycle's cost stays bounded however long the run has been going."""
        d = self.d
        return DecisionRequest(
            current=_similarity.search_ranges(values, d.similarity_threshold) if values else (),
            threshold=float(d.similarity_threshold),
            exclude=tuple(exclude_ids),
            limit=d.max_similar_states * d.state_perceptions,
            window_ns=round(d.cluster_window_seconds * 1e9),
            min_names=d.max_perception_name_count,
            max_similar=d.max_similar_states,
            state_id=state_id,
            rel_filter=self.rel_filter,
            max_hops=d.max_hops,
            cost_per_step=float(d.cost_per_step),
            max_paths=d.max_paths,
        )

    def _candidates(self, inputs: DecisionInputs) -> tuple[list[CandidatePath], list[list[_paths.Step]]]:
        built = []
        for path in inputs.paths:
            steps = _paths.plan_steps(path)
            built.append((_paths.candidate(path, steps, self.d.cost_per_step), path.rank, steps))
        built.sort(key=lambda b: _paths.order_key(b[0], b[1]))
        return [b[0] for b in built], [b[2] for b in built]

    # ------------------------------------------------------------------ the plan

    def _plan(self, now_ns: int, steps: list[_paths.Step]) -> tuple[list[PlanStep], list[Event]]:
        nodes = self.memory.plan_nodes(sorted({s for _, s in steps if s is not None}), sorted({a for a, _ in steps}))
        plan: list[PlanStep] = []
        events: list[Event] = []
        for original, after in steps:
            state = nodes.states.get(after) if after is not None else None
            expected = state.value_map() if state is not None else {}
            action = nodes.actions.get(original)
            if action is None:
                raise GraphError(
                    f"run {self.memory.run_id}: the chosen path replays macro-action {original}, "
                    "but the memory has no Action with that id",
                    hint="re-project the run's log (mhbp project) so every Action is in the graph",
                )
            copy_id = self.ctx.ids.next()
            events.append(MacroActionCreated(
                t_ns=now_ns, action_id=copy_id, engine=self.name, calls=action.calls, parents=(original,),
                cost=action.cost, direction=action.direction,
            ))
            plan.append(PlanStep(action_id=copy_id, calls=action.calls, expected=expected))
        return plan, events

    # ------------------------------------------------------------------ fallbacks and reasons

    def _explore(self) -> str:
        return "brainstorm" if self._action_count >= 2 else "babble"

    def _undecided(self) -> str:
        if self.d.perceive_when_undecided:
            return "perceive"
        if self.d.explore_when_undecided:
            return self._explore()
        return "nothing"

    def _decided_reason(self, candidates: list[CandidatePath], chosen: int, similar: list[int]) -> str:
        path = candidates[chosen]
        number = sum(1 for c in candidates[: chosen + 1] if c.start_state == path.start_state)
        return (
            f"decided to follow path number {number} starting in state {path.start_state}; "
            f"path(policy)Value = {path.value!r} > {self._limit_text()}; "
            f"{len(path.action_ids)} macro-action(s) to replay"
        )

    def _undecided_reason(self, candidates: list[CandidatePath], best: float | None) -> str:
        if best is None:
            return NOT_FOUND
        if best <= self.threshold:
            return (
                f"no path (policy) beats {self._limit_text(beats=True)}; "
                f"best path(policy)Value = {best!r} - CANNOT DECIDE based on experience"
            )
        above = "the cost of doing nothing" if self.d.threshold_reading == "prose" else "pathsMaxValue"
        return f"the paths (policies) above {above} replay no macro-action - CANNOT DECIDE based on experience"

    def _limit_text(self, beats: bool = False) -> str:
        """The threshold in a reason; a ``prose`` run (every log before the setting) keeps its words."""
        cost = self.d.cost_of_doing_nothing
        if self.d.threshold_reading == "prose":
            return f"the cost of doing nothing ({cost!r})" if beats else f"cost of doing nothing ({cost!r})"
        if beats:
            return f"pathsMaxValue ({self.threshold!r}, from the cost of doing nothing {cost!r})"
        return f"pathsMaxValue ({self.threshold!r})"
