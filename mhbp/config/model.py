"""The run config: typed, documented fields; defaults are the thesis baseline (table 13).

A config is resolved from ``mhbp/experiments/<name>.toml`` files, each naming the
experiment it ``extends`` and carrying only its own changes. The resolved config
is written into every log's run header (``RunConfig.to_dict()``), and a replay
rebuilds it from there (``mhbp.config.schema.config_from_dict``, as strict as a TOML file).

Sections map one-to-one to TOML tables: ``[run]``, ``[body]``, ``[micro_actions]``,
``[pain]``, ``[perception]``, ``[babbling]``, ``[brainstorm]``, ``[tutor]``,
``[decision]``, ``[graph]``, ``[engines]`` (with one table per engine, ``[engines.<name>]``),
``[task]`` (an episodic task of the environment, ``mhbp.tasks``; ``kind = "none"`` by default).

Every numeric field has a documented range (``ranged(default, low, high)``, a
:class:`~mhbp.config.fields.Range` in the field's metadata; ``mhbp experiments show`` prints it
beside each value and :func:`~mhbp.config.fields.check_fields` checks it): a value outside it is
refused when the config is read, so a config that validates also runs and ends. An engine's own
``Config`` dataclass gives its numbers ranges the same way.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from mhbp.config.fields import SUBTABLES, ranged

ALL_FUNCTIONS = (
    "function_0001",
    "function_0002",
    "function_0003",
    "function_0004",
    "function_0005",
    "function_0006",
    "function_0007",
)


@dataclass(frozen=True)
class RunSection:
    """Timing of the simulation."""

    sim_seconds: float = ranged(60.0, 0, 86_400, low_open=True)
    """How long a recording runs, in simulated seconds."""
    timestep: float = ranged(0.002, 1e-4, 0.01)
    """MuJoCo's fixed integration step, in seconds."""
    micro_action_seconds: float = ranged(0.25, 0.01, 60.0)
    """Simulation time one micro-action takes (motors need time to move)."""
    joint_state_hz: float = ranged(5.0, 0, 100.0)
    """Rate of JointStates events, for viewing only."""
    flush_seconds: float = ranged(1.0, 0.01, 3_600.0)
    """The log's chunks are closed at least this often in simulation time."""


@dataclass(frozen=True)
class BodySection:
    path: str = "atlas"
    """``atlas`` (the shipped body, ``mhbp/body/atlas.xml``) or a path to another MJCF file."""


@dataclass(frozen=True)
class MicroActionsSection:
    """Which micro-actions and motors the engines may use."""

    enabled: tuple[str, ...] = ALL_FUNCTIONS
    """Micro-actions the engines may put into macro-actions (experiment 1 removes function_0006)."""
    out_motors: tuple[str, ...] = ()
    """Motors that ``out`` micro-actions may move; empty = every motor (experiment 10: right arm)."""
    in_motors: tuple[str, ...] = ()
    """Motors that ``in`` micro-actions may perceive; empty = every motor."""
    relative_step: float = ranged(0.5, 0, 10.0)
    """Largest |delta| (radians) that function_0007 draws for a relative move."""
    f0007_keeps_position: bool = False
    """Thesis bug fixed in experiment 8: False = function_0007 does not update the controller's remembered position."""
    f0007_perceives: bool = False
    """Experiment 8: function_0007 also calls function_0005 on the motor it moved."""
    wait_seconds: float = ranged(0.5, 0, 60.0)
    """Default duration of function_0004 (do nothing)."""


@dataclass(frozen=True)
class PainSection:
    recorded: bool = False
    """Thesis bug fixed in experiment 7: False = pain is felt (clipped) but no pain Reward is recorded."""
    penalty: float = ranged(-0.5, -1_000.0, 0)
    """Value of the pain Reward for a commanded position outside a joint's range."""
    painless_reward: float = ranged(0.0, 0, 1_000.0)
    """Automatic reward for a move without pain; experiment 9 sets +0.5 (0 = off)."""


@dataclass(frozen=True)
class PerceptionSection:
    """The attention mechanism: what is perceived, how much."""

    per_cycle: int = ranged(0, 0, 100)
    """Extra motor perceptions the agent takes every Decision Engine cycle (experiment 5 raises it)."""
    focus: tuple[str, ...] = ()
    """PerceptionFocus (table 11): motors perceived first; empty = any."""


@dataclass(frozen=True)
class BabblingSection:
    enabled: bool = True
    mode: str = "repeat"
    """``repeat``: one micro-action, same parameters, n times (fig. 32). ``in_out`` (experiment 7):
    ``out`` repeats one micro-action with fresh random parameters, ``in`` combines different perceptions."""
    interval_seconds: float = ranged(2.0, 0, 86_400.0)
    """Own timer of the baseline (uncoordinated with the Decision Engine); 0 = only when asked.
    Without ``own_timer``, the time after a babble at which it is "time to Babble" again."""
    own_timer: bool = True
    """True: ``interval_seconds`` drives a babbling timer of its own (the baseline's, "not coordinated
    with the Decision Engine"). False (experiment 11, exploration "only when the Decision Engine
    cannot decide"): no timer of its own; when the Decision Engine explores, it babbles instead of
    brainstorming once ``interval_seconds`` (grown by ``decrease_rate``) have passed since its last
    babble, as its log shows ("no actions to brainstorm or time to Babble. Lets do some babbling",
    figs. 43, 44). Left out of the header when True, so runs without it keep their run ids."""
    min_repeat: int = ranged(2, 1, 100)
    max_repeat: int = ranged(5, 1, 100)
    """n in fig. 32 is drawn from [min_repeat, max_repeat]; also MacroActionMaxSize for babbling."""
    decrease_rate: float = ranged(0.0, 0, 10.0)
    """BabblingDecreaseRate (table 11): the babbling timer's interval grows by this factor per babble."""
    in_weight: float = ranged(1.0, 0, 1_000.0)
    """Relative weight of each ``in`` (perception) micro-action when babbling draws the micro-action
    to repeat; every ``out`` micro-action weighs 1. Experiment 5 raises it ("increase ... the
    frequency of perception micro-actions"); 1 = uniform draw over the enabled micro-actions."""


@dataclass(frozen=True)
class BrainstormSection:
    enabled: bool = True
    interval_seconds: float = ranged(3.0, 0, 86_400.0)
    """Own timer of the baseline; 0 = only when asked."""
    nudge: float = ranged(0.5, 0, 100.0)
    """Numeric parameters change by ``randint(0,1) - 0.5`` times ``2 * nudge`` (fig. 34: ±0.5)."""
    pausing: float = ranged(0.0, 0, 86_400.0)
    """BrainstormingPausing (table 11): simulated seconds the engine rests after each brainstorm."""
    max_size: int = ranged(8, 1, 100)
    """MacroActionMaxSize (table 11) for brainstormed macro-actions."""


@dataclass(frozen=True)
class TutorSection:
    """The feedback the Understanding Engine turns into Reward nodes."""

    kind: str = "scripted"
    """``scripted`` (seeded, deterministic), ``human`` (local socket) or ``none``."""
    reward: float = ranged(1.0, -1_000.0, 1_000.0)
    """Tutor reward (experiment 4: 10)."""
    penalty: float = ranged(-1.0, -1_000.0, 1_000.0)
    """Tutor penalty (experiment 4: -10)."""
    task: str = "none"
    """What the scripted tutor rewards: ``none`` (it never rewards; the supervisor before
    experiment 11) or a task of ``TUTOR_TASKS``, e.g. ``right_hand_above_head`` (experiment 11)."""
    probability: float = ranged(1.0, 0, 1.0)
    """Chance that the scripted tutor reacts when it checks and the task is met: 1 = every time (a
    consistent supervisor, experiments before 11); experiment 11 sets 0.5, the thesis's "sometimes"."""
    penalize_otherwise: bool = False
    """Scripted tutor also gives the penalty when the task is not met."""
    interval_seconds: float = ranged(1.0, 0, 86_400.0)
    """How often the scripted tutor looks at the body."""


@dataclass(frozen=True)
class DecisionSection:
    enabled: bool = True
    interval_seconds: float = ranged(1.0, 0, 86_400.0)
    """Simulation time between Decision Engine cycles."""
    cost_of_doing_nothing: float = ranged(-1.0, -1_000.0, 1_000.0)
    """The (negative) cost of doing nothing; with ``threshold_reading`` it sets the value a path must beat."""
    threshold_reading: str = "pseudocode"
    """How the cost of doing nothing becomes the decision threshold: ``pseudocode`` (fig. 39,
    ``pathsMaxValue = -costOfDoingNothing``: a path must beat +1 when the cost is -1) or ``prose``
    ("a penalty outcome less negative than the cost of doing nothing ... is still worth
    following": a path must beat the cost itself, -1). Headers without the key read ``prose``."""
    cost_per_step: float = ranged(0.0, 0, 1_000.0)
    """Discount per relationship of a path (experiment 3)."""
    max_hops: int = ranged(10, 1, 100)
    """Longest path searched from a similar state to a reward (experiment 4: 50, experiment 9: 10)."""
    similarity_threshold: float = ranged(0.01, 0, 1_000.0)
    """Per-perception |difference| under which two readings count as similar (experiment 11: 0.1)."""
    max_perception_name_count: int = ranged(0, 0, 1_000)
    """A similar past state must share at least this many perception names (experiment 4: 5)."""
    cluster_window_seconds: float = ranged(2.0, 0, 86_400.0)
    """Similar readings within this time window form one cluster; the most populated wins."""
    state_perceptions: int = ranged(100, 1, 10_000)
    """DecisionEngineStateNodes (table 11): newest perceptions that make a State."""
    max_similar_states: int = ranged(50, 1, 10_000)
    max_paths: int = ranged(200, 1, 10_000)
    """Bound on candidate paths considered per cycle."""
    differ_too_much: float = ranged(0.5, 0, 1_000.0)
    """Max |difference| of a perception between expected and actual state before the plan is dropped."""
    explore_when_undecided: bool = False
    """Experiment 2: when no path is followed, brainstorm (or babble if nothing to brainstorm)."""
    explore_after_policy: bool = False
    """Experiment 4: after following a path to a reward, brainstorm or babble from there."""
    perceive_when_undecided: bool = False
    """Experiment 8: when no path is followed, babble ``in`` (perceive more) first."""
    memory: str = "inproc"
    """Where the engines read their memory: ``inproc`` (the in-process episode memory, no database
    needed) or ``neo4j`` (the live graph). Both give the same log, so it is how a run is computed,
    not what it is: it is left out of the run header (``RunConfig.to_dict``)."""


@dataclass(frozen=True)
class EnginesSection:
    """Engines beyond the four built-in ones (the thesis's "Engine X"), and each engine's own table."""

    extra: tuple[str, ...] = ()
    """Engines to run, each named by a registered name (e.g. ``curiosity``), an entry point of the
    group ``mhbp.engines`` or ``"package.module:Class"`` (see ``mhbp.registry``); each runs
    on its own timer after the built-in engines, in this order."""
    interval_seconds: float = ranged(1.0, 0.01, 86_400.0)
    """Simulation time between two ticks of each extra engine."""
    tables: tuple[tuple[str, Any], ...] = field(default=(), metadata={SUBTABLES: True})
    """Each engine's own settings, ``(engine name, its Config instance)`` by name: the
    ``[engines.<name>]`` tables (not a key of ``[engines]``); see ``mhbp.config.engine_tables``."""

    def settings(self, name: str) -> Any | None:
        """The settings of engine ``name`` (an instance of its ``Config``), or None."""
        return dict(self.tables).get(name)


@dataclass(frozen=True)
class GraphSection:
    sequence_rel: str = "SEQUENCE"
    """Type of the chronological State/Reward chain (experiment 6: ``SpecificSEQUENCE``)."""
    created_rel: bool = False
    """Experiment 6: ``(Action)-[:CREATED]->(Perception)``."""
    generic_sequence: bool = False
    """Experiment 6: ``GenericSEQUENCE`` through Action, State and Reward nodes in time order."""


TASK_KINDS = ("none", "arm-over-head", "arm-over-head-distractor", "reach")
"""The episodic tasks of ``[task] kind`` (``mhbp.tasks``)."""
TASK_REWARDS = ("task", "shuffled")
"""How a task check rewards (``[task] rewards``)."""


@dataclass(frozen=True)
class TaskSection:
    """An episodic task the environment runs (``mhbp.tasks``): resets, checks and rewards, logged as events."""

    kind: str = "none"
    """``none`` (no task: nothing changes), ``arm-over-head`` (right hand above the head),
    ``arm-over-head-distractor`` (the same; its benchmark preset adds pain, painless rewards and
    probability 0.5) or ``reach`` (right hand within ``reach_radius`` of a target given as perceptions)."""
    episode_seconds: float = ranged(20.0, 0.01, 86_400.0)
    """Length of one episode; each starts by setting the right arm to one of the task's low poses."""
    check_seconds: float = ranged(1.0, 0.01, 86_400.0)
    """Time between two checks of the task within an episode (the first one after ``check_seconds``)."""
    reward: float = ranged(10.0, -1_000.0, 1_000.0)
    """Reward a check gives when the task holds (a ``FeedbackGiven`` with source ``task``)."""
    probability: float = ranged(1.0, 0, 1.0)
    """Chance that a check whose task holds rewards (the distractor preset sets 0.5)."""
    rewards: str = "task"
    """``task`` (reward when the task holds) or ``shuffled`` (reward with probability ``shuffled_rate``
    at each check, whether the task holds or not: rewards at a rate but not tied to the task)."""
    shuffled_rate: float = ranged(0.5, 0, 1.0)
    """Chance of a reward per check with ``rewards = "shuffled"``."""
    reach_radius: float = ranged(0.15, 0.001, 10.0)
    """``reach``: the task holds while the right-hand site is within this distance (m) of the target."""


@dataclass(frozen=True)
class RunConfig:
    """A fully resolved run config."""

    experiment: str = "baseline"
    """Name of the experiment file this config was resolved from (its stem, e.g. ``experiment-08``)."""
    description: str = ""
    """One-line summary of what the experiment changes (not inherited from the parent)."""
    run: RunSection = field(default_factory=RunSection)
    body: BodySection = field(default_factory=BodySection)
    micro_actions: MicroActionsSection = field(default_factory=MicroActionsSection)
    pain: PainSection = field(default_factory=PainSection)
    perception: PerceptionSection = field(default_factory=PerceptionSection)
    babbling: BabblingSection = field(default_factory=BabblingSection)
    brainstorm: BrainstormSection = field(default_factory=BrainstormSection)
    tutor: TutorSection = field(default_factory=TutorSection)
    decision: DecisionSection = field(default_factory=DecisionSection)
    graph: GraphSection = field(default_factory=GraphSection)
    engines: EnginesSection = field(default_factory=EnginesSection)
    task: TaskSection = field(default_factory=TaskSection)
    thesis_result: str = ""
    """What the thesis reported for this experiment (not inherited from the parent); the report
    prints it next to what a run shows."""

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form (tuples become lists), as written into the run header; each
        engine's settings are a table of ``engines`` named after the engine.

        Settings that choose only how a run is computed, never its events (``decision.memory``),
        are left out, so the header (and the run id) is the same whichever is chosen. A ``[task]``
        of kind ``none`` is left out too: a run without a task has the header (and run id) it had
        before tasks existed, and a header without the section reads the defaults."""
        data = _plain(dataclasses.asdict(self))
        data["engines"].pop("tables")
        for name, settings in self.engines.tables:
            data["engines"][name] = _plain(dataclasses.asdict(settings))
        for section, key in HOW_NOT_WHAT:
            data[section].pop(key, None)
        for section, key in DEFAULT_LEFT_OUT:
            if data[section].get(key) == getattr(type(getattr(self, section))(), key):
                data[section].pop(key)
        if self.task == TaskSection():
            data.pop("task")
        return data


HOW_NOT_WHAT: tuple[tuple[str, str], ...] = (("decision", "memory"),)
"""``(section, key)`` of settings left out of the run header: they cannot change a run's events."""
DEFAULT_LEFT_OUT: tuple[tuple[str, str], ...] = (("babbling", "own_timer"),)
"""``(section, key)`` of settings added after logs were shipped: left out of the header at their
default, so a run that does not use them has the header (and run id) it had before; a header
without them reads the default."""


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value
