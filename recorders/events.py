"""Event types: everything the agent perceives, does and is told.

Each event is a frozen dataclass with a ``KIND`` (its channel, ``/mhbp/<topic>``)
and a ``VERSION`` (its schema version). Events are the only writes of mHBP: the
graph and the tables are derived from them.

Conventions every producer and consumer relies on:

* ``t_ns`` is simulation time in integer nanoseconds, never the wall clock.
* Node ids (``action_id``, ``perception_id``, ``state_id``, ``reward_id``) come from
  **one per-run counter shared by all node kinds**, starting at 1, so an id names
  one node of a run whatever its label, and a path can be written as a list of ids.
* Lists are tuples (events are immutable); JSON turns them into arrays.
* Floats must be finite; encoding refuses NaN and infinity.

Bytes (schema version 2, :func:`encode`): ``{"v":<version>,`` then the fields in sorted key
order as msgspec writes them (no spaces, dict keys sorted, shortest round-trip floats: ``2e-7``).
Version-1 logs (Python's ``json``: ``"v"`` among the sorted keys, ``2e-07``) still decode.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import msgspec

from mhbp.errors import LogCorruptError, LogVersionError, did_you_mean
from recorders import _codec
from recorders._codec import plain

SCHEMA_VERSION = 2
"""Version of the event schema as a whole (and of its bytes); written into every run header.
2: msgspec's canonical JSON (``"v"`` first, ``2e-7``); 1: Python's ``json`` (still read)."""


@dataclass(frozen=True)
class Event:
    """Base of all events."""

    KIND: ClassVar[str] = ""
    TOPIC: ClassVar[str] = ""
    VERSION: ClassVar[int] = 1

    t_ns: int


# --------------------------------------------------------------------------- nested values


@dataclass(frozen=True)
class MicroCall:
    """One micro-action call inside a macro-action (one element of thesis fig. 15).

    ``params`` values are JSON literals (number, string, bool) or a random spec
    ``{"random": "uniform", "low": a, "high": b}`` drawn from the executing
    engine's own generator when the call runs (the thesis's ``"random.random()"``).
    """

    function: str
    params: dict[str, Any] = field(default_factory=dict)
    enabled: bool = True


@dataclass(frozen=True)
class CandidatePath:
    """One path from a similar past State to a Reward, as the Decision Engine valued it."""

    start_state: int
    node_ids: tuple[int, ...]
    """Ids of the State and Reward nodes along the path, start first, the Reward last."""
    rewards: tuple[float, ...]
    """Values of the Reward nodes on the path, in path order."""
    steps: int
    """Number of relationships in the path."""
    value: float
    """Sum of rewards minus ``steps * cost_per_step``."""
    action_ids: tuple[int, ...]
    """Macro-actions to replay, in order: the ``action_ids`` of the States after the start, then the
    path's closing actions (those of the first State after the final Reward, if created no later
    than that Reward, or else the Reward's own ``action_id``)."""


# --------------------------------------------------------------------------- events


@dataclass(frozen=True)
class RunStarted(Event):
    """The run header: first message of every log, also stored as MCAP metadata."""

    KIND: ClassVar[str] = "run_started"
    TOPIC: ClassVar[str] = "/mhbp/run"

    run_id: str
    experiment: str
    seed: int
    config: dict[str, Any]
    """The resolved run config (``RunConfig.to_dict()``)."""
    body_name: str
    body_sha256: str
    versions: dict[str, str]
    """Versions of everything that changes bytes: mhbp, mujoco, mcap, zstandard, numpy, python."""
    schema_version: int = SCHEMA_VERSION


@dataclass(frozen=True)
class MacroActionCreated(Event):
    """An engine created a macro-action (an ``Action`` node)."""

    KIND: ClassVar[str] = "macro_action_created"
    TOPIC: ClassVar[str] = "/mhbp/action"

    action_id: int
    engine: str
    """Registered name of the creating engine: ``babbling``, ``brainstorm``, ``decision`` …"""
    calls: tuple[MicroCall, ...]
    parents: tuple[int, ...] = ()
    """Action ids this one was combined from (brainstorm), or replayed from (decision)."""
    cost: float = 0.0
    direction: str = "out"
    """``in`` (only perception calls), ``out`` (no perception calls) or ``mixed``."""


@dataclass(frozen=True)
class MicroActionExecuted(Event):
    """The controller executed one micro-action call of a macro-action."""

    KIND: ClassVar[str] = "micro_action_executed"
    TOPIC: ClassVar[str] = "/mhbp/micro"

    action_id: int
    index: int
    """Position of the call inside its macro-action."""
    function: str
    params: dict[str, Any]
    """Resolved parameters (random specs already drawn)."""
    direction: str
    joint: str | None = None
    commanded: float | None = None
    """Position the call asked for (radians), before clipping."""
    applied: float | None = None
    """Position actually sent to the actuator, after clipping to the joint range."""
    pain: bool = False
    """True when ``commanded`` was outside the joint's range and had to be clipped."""


@dataclass(frozen=True)
class PerceptionRecorded(Event):
    """A perception was read (attention: only what a perception micro-action read exists)."""

    KIND: ClassVar[str] = "perception_recorded"
    TOPIC: ClassVar[str] = "/mhbp/perception"

    perception_id: int
    name: str
    """Motor name (``RArmEly``) or sensor channel (``head_gyro.x``)."""
    value: float
    action_id: int | None = None
    """The macro-action whose micro-action caused this reading (a ``CREATED`` relationship)."""
    source: str = "motor"
    """``motor``, ``sensor`` or ``task`` (a task's target, given by the environment)."""


@dataclass(frozen=True)
class FeedbackGiven(Event):
    """A reward or penalty (a ``Reward`` node; a penalty has a negative value)."""

    KIND: ClassVar[str] = "feedback_given"
    TOPIC: ClassVar[str] = "/mhbp/feedback"

    reward_id: int
    value: float
    source: str
    """``tutor``, ``pain``, ``painless``, ``intrinsic`` or ``task`` (a task check's reward)."""
    note: str = ""
    action_id: int | None = None
    """The macro-action the feedback is about, when known (pain and painless rewards)."""


@dataclass(frozen=True)
class StateCreated(Event):
    """The Decision Engine classified the current perceptions into a ``State`` node."""

    KIND: ClassVar[str] = "state_created"
    TOPIC: ClassVar[str] = "/mhbp/state"

    state_id: int
    perception_ids: tuple[int, ...]
    """The perceptions that support the state (newest first, at most ``state_perceptions``)."""
    values: dict[str, float]
    """Perception name → value of the newest reading of each name among ``perception_ids``."""
    action_ids: tuple[int, ...] = ()
    """Macro-actions executed (started) since the previous State, in order."""


@dataclass(frozen=True)
class DecisionMade(Event):
    """One Decision Engine cycle: what it found, what it valued, what it did."""

    KIND: ClassVar[str] = "decision_made"
    TOPIC: ClassVar[str] = "/mhbp/decision"

    cycle: int
    state_id: int
    similar_states: tuple[int, ...]
    candidates: tuple[CandidatePath, ...]
    chosen: int | None
    """Index into ``candidates`` of the path followed, or None."""
    best_value: float | None
    outcome: str
    """``decide``, ``brainstorm``, ``babble``, ``perceive``, ``nothing`` or ``drift``."""
    reason: str


@dataclass(frozen=True)
class JointStates(Event):
    """Body joint positions (and velocities) at a low rate, for viewing (never used by a decision).

    Version 2 added ``velocities``; a version-1 payload is upcast with ``velocities = {}``.
    """

    KIND: ClassVar[str] = "joint_states"
    TOPIC: ClassVar[str] = "/mhbp/joints"
    VERSION: ClassVar[int] = 2

    positions: dict[str, float]
    """Joint name → position (radians)."""
    velocities: dict[str, float] = field(default_factory=dict)
    """Joint name → velocity (rad/s); empty when the producer did not record them (and in v1 logs)."""


@dataclass(frozen=True)
class InputRejected(Event):
    """External (tutor) messages were refused: malformed, oversized or unauthenticated.

    Version 2 added ``count``: a flood of refused messages is logged as a few events, each standing
    for ``count`` messages (``reason`` is the first one's, ``size`` the largest); a version-1 payload
    is upcast with ``count = 1``.
    """

    KIND: ClassVar[str] = "input_rejected"
    TOPIC: ClassVar[str] = "/mhbp/input"
    VERSION: ClassVar[int] = 2

    reason: str
    size: int = 0
    count: int = 1
    """How many refused messages this event stands for."""


@dataclass(frozen=True)
class ActionChosen(Event):
    """An agent outside mHBP chose the next action of an engine it drives (``mhbp.gym``: one Gymnasium
    ``step``). External input, like a human tutor's reward: logged at the simulation time it is
    applied (the engine's tick), just before the macro-action it becomes, and re-applied from the
    log by a replay (:mod:`mhbp.run.inputs`)."""

    KIND: ClassVar[str] = "action_chosen"
    TOPIC: ClassVar[str] = "/mhbp/input/action"

    engine: str
    """How ``engines.extra`` names the engine that carries it out (``gym``, ``ppo``, ``dqn``)."""
    action: int
    """Index into the engine's action set (the environment's ``Discrete`` action)."""
    label: str
    """What the action is: ``stay``, or a joint and its relative move (``RArmShx+0.6``)."""


@dataclass(frozen=True)
class EpisodeStarted(Event):
    """The task environment started an episode (``[task]``, ``mhbp.tasks``): it set the right arm to a
    low pose. Learners must not read it (it is the environment's record, not a perception)."""

    KIND: ClassVar[str] = "episode_started"
    TOPIC: ClassVar[str] = "/mhbp/task/episode"

    episode: int
    """Episode number, from 0."""
    task: str
    """The task kind (``arm-over-head``, ``arm-over-head-distractor``, ``reach``)."""
    pose: int
    """Index of the low pose in the task's table."""
    positions: dict[str, float]
    """Joint name → the position the environment set (radians)."""
    target: tuple[float, ...] = ()
    """``reach``: the target (x, y, z in metres); empty for the other tasks."""


@dataclass(frozen=True)
class TaskChecked(Event):
    """One check of the task within an episode (whether it held, and the reward the check gave)."""

    KIND: ClassVar[str] = "task_checked"
    TOPIC: ClassVar[str] = "/mhbp/task/check"

    episode: int
    check: int
    """1 .. checks per episode."""
    holds: bool
    reward: float
    """What the check gave (the ``FeedbackGiven`` with source ``task`` that follows it), 0.0 if nothing."""


@dataclass(frozen=True)
class RunEnded(Event):
    """Last message of a complete run."""

    KIND: ClassVar[str] = "run_ended"
    TOPIC: ClassVar[str] = "/mhbp/end"

    reason: str
    """``completed``, ``interrupted`` (Ctrl-C) or ``error: …``."""


EVENT_TYPES: dict[str, type[Event]] = {
    cls.KIND: cls
    for cls in (
        RunStarted,
        MacroActionCreated,
        MicroActionExecuted,
        PerceptionRecorded,
        FeedbackGiven,
        StateCreated,
        DecisionMade,
        JointStates,
        InputRejected,
        ActionChosen,
        EpisodeStarted,
        TaskChecked,
        RunEnded,
    )
}

TOPIC_KINDS: dict[str, str] = {cls.TOPIC: kind for kind, cls in EVENT_TYPES.items()}
"""MCAP topic → event kind (how a channel without ``kind`` metadata is read)."""
if len(TOPIC_KINDS) != len(EVENT_TYPES):  # pragma: no cover - guards edits of this module
    raise RuntimeError("two event kinds share one MCAP topic")

NODE_ID_FIELDS: dict[str, str] = {
    MacroActionCreated.KIND: "action_id",
    PerceptionRecorded.KIND: "perception_id",
    FeedbackGiven.KIND: "reward_id",
    StateCreated.KIND: "state_id",
}
"""For the event kinds that create a graph node: the field holding the node id."""


# --------------------------------------------------------------------------- upcasting

Upcaster = Callable[[dict[str, Any]], dict[str, Any]]
UPCASTERS: dict[tuple[str, int], Upcaster] = {}
"""``(kind, from_version)`` → function turning a version-``from_version`` payload into the next version."""


def upcaster(kind: str, from_version: int) -> Callable[[Upcaster], Upcaster]:
    """Register a function that lifts a ``kind`` payload from ``from_version`` to ``from_version + 1``."""

    def register(fn: Upcaster) -> Upcaster:
        UPCASTERS[(kind, from_version)] = fn
        return fn

    return register


@upcaster(JointStates.KIND, 1)
def _joint_states_v1_to_v2(data: dict[str, Any]) -> dict[str, Any]:
    """Version 1 had positions only: velocities were not recorded."""
    return {**data, "velocities": {}}


@upcaster(InputRejected.KIND, 1)
def _input_rejected_v1_to_v2(data: dict[str, Any]) -> dict[str, Any]:
    """Version 1 logged every refused message as its own event."""
    return {**data, "count": 1}


# --------------------------------------------------------------------------- encoding


def event_type(kind: str) -> type[Event]:
    """The event class for ``kind``; an unknown kind is a :class:`LogVersionError`."""
    try:
        return EVENT_TYPES[kind]
    except KeyError:
        raise LogVersionError(
            f"unknown event kind '{kind}'{did_you_mean(kind, EVENT_TYPES.keys())}",
            hint="the log was written by another program or a newer mHBP",
        ) from None


def to_dict(event: Event) -> dict[str, Any]:
    """The JSON payload of an event: its fields plus ``"v"`` (its schema version)."""
    payload = {"v": type(event).VERSION}
    payload.update(plain(event))
    return payload


def encode(event: Event) -> bytes:
    """Canonical JSON bytes (see the module docstring), within :func:`check_bounds` (finite floats …)."""
    cls = type(event)
    body = _codec.encode_fields(event)
    data = _PREFIX.get(cls.VERSION) or _prefix(cls.VERSION)
    data += body[1:]
    check_encoded(event, data)
    return data


def check_encoded(event: Event, data: bytes) -> None:
    """The bounds check of :func:`encode` on ``data``, the event's bytes as :func:`encode` makes them
    (the log writer encodes straight into its chunk and calls this only for bytes its own, cheaper
    filter cannot clear: see :mod:`recorders.writer`). Raises :class:`LogVersionError`."""
    if _codec.suspect(data, MAX_STRING, MAX_DEPTH) or (b"null" in data and not math.isfinite(_codec.float_sum(event))):
        try:
            payload = to_dict(event)
        except ValueError as exc:
            raise LogVersionError(f"{event.KIND} at t={event.t_ns} ns has a non-finite number: {exc}") from None
        try:
            check_bounds(payload, event.KIND)
        except LogCorruptError as exc:
            raise LogVersionError(f"{exc.message} (at t={event.t_ns} ns); refusing to write it") from None


_PREFIX: dict[int, bytes] = {}
"""Schema version → the bytes every payload of that version starts with."""


def _prefix(version: int) -> bytes:
    _PREFIX[version] = b'{"v":%d,' % version
    return _PREFIX[version]


def from_dict(kind: str, payload: dict[str, Any]) -> Event:
    """Build a typed event from a payload, upcasting an older version; refuse a newer one."""
    cls = event_type(kind)
    data = dict(payload)
    version = data.pop("v", 1)
    if not isinstance(version, int) or version < 1:
        raise LogVersionError(f"{kind} event has an invalid schema version {version!r}")
    if version > cls.VERSION:
        raise LogVersionError(
            f"{kind} event has schema version {version}, newer than this mHBP understands ({cls.VERSION})",
            hint="upgrade mhbp to read this log",
        )
    while version < cls.VERSION:
        step = UPCASTERS.get((kind, version))
        if step is None:
            raise LogVersionError(f"no upcaster for {kind} version {version} → {version + 1}")
        data = step(data)
        version += 1
    unknown = data.keys() - _codec.names_of(cls)
    if unknown:
        raise LogVersionError(f"{kind}: unknown field(s) {sorted(unknown)} for {cls.__name__}")
    return _codec.convert(cls, data, kind)


MAX_DEPTH = 16
"""Deepest nesting of arrays and objects in an event payload (real events stay under 6)."""
MAX_STRING = 4096
"""Longest string (characters) in an event payload: a name, a note, a reason (Neo4j cannot index
much more than 8 kB, and no real event comes near)."""
MIN_INT, MAX_INT = -(2**63), 2**63 - 1
"""Integers are 64-bit signed, as in Neo4j and Parquet."""
_DIGITS = 20
"""Characters of the longest literal that can be in the int64 range (sign included)."""


def check_bounds(payload: Any, kind: str) -> None:
    """Refuse a payload nested deeper than :data:`MAX_DEPTH`, with an integer outside int64, a string
    longer than :data:`MAX_STRING` or a non-finite float. Encoding and decoding both apply it, so no
    command ever writes or stores what another refuses. Iterative: a crafted depth cannot overflow."""
    stack: list[tuple[Any, int]] = [(payload, 1)]
    while stack:
        value, depth = stack.pop()
        cls = type(value)
        if cls is str:
            if len(value) > MAX_STRING:
                raise _out_of_bounds(kind, f"a string of {len(value)} characters (limit {MAX_STRING})")
        elif cls is int:
            if not MIN_INT <= value <= MAX_INT:
                raise _out_of_bounds(kind, f"the integer {_short(value)} outside the 64-bit range")
        elif cls is float:
            if value != value or value in (_INF, -_INF):
                raise _out_of_bounds(kind, f"the non-finite number {value!r}")
        elif cls is dict or cls is list or cls is tuple:
            if depth > MAX_DEPTH:
                raise _out_of_bounds(kind, f"arrays/objects nested deeper than {MAX_DEPTH}")
            items = value.items() if cls is dict else enumerate(value)
            for key, item in items:
                if cls is dict and len(key) > MAX_STRING:
                    raise _out_of_bounds(kind, f"a key of {len(key)} characters (limit {MAX_STRING})")
                if type(item) in _LEAVES:
                    continue
                stack.append((item, depth + 1))


_INF = float("inf")
_LEAVES = frozenset({bool, type(None)})


def _short(value: int) -> str:
    text = str(value) if value.bit_length() < 400 else f"of {value.bit_length()} bits"
    return text if len(text) <= 40 else text[:20] + "…"


def _out_of_bounds(kind: str, what: str) -> LogCorruptError:
    return LogCorruptError(
        f"{kind} event holds {what}",
        hint="mHBP never writes such an event: the log was damaged or crafted",
    )


def _parse_int(text: str) -> int:
    if len(text) > _DIGITS:
        raise _BigInt(text)
    return int(text)


def _parse_constant(text: str) -> Any:
    raise _NonFinite(text)


class _BigInt(ValueError):
    pass


class _NonFinite(ValueError):
    pass


_DECODER = json.JSONDecoder(parse_int=_parse_int, parse_constant=_parse_constant)


def decode(kind: str, data: bytes) -> Event:
    """Parse one message's JSON bytes into a typed event (bounded: see :func:`check_bounds`).

    The usual message (this version's prefix, nothing that could break a bound) is decoded by
    msgspec straight into the event; anything else (an older version, a suspect payload, bytes
    msgspec refuses) takes the checked path below, which names what is wrong."""
    cls = event_type(kind)
    prefix = _PREFIX.get(cls.VERSION) or _prefix(cls.VERSION)
    if data.startswith(prefix) and not _codec.suspect(data, MAX_STRING, MAX_DEPTH):
        try:
            event = _codec.decode_as(cls, data)
        except LogVersionError as exc:
            raise LogVersionError(f"{kind} message: {exc.message}") from None
        except (msgspec.DecodeError, RecursionError):
            pass  # not JSON msgspec accepts: the checked path below says why
        else:
            return event
    return _decode_checked(kind, data)


def _decode_checked(kind: str, data: bytes) -> Event:
    try:
        payload = _DECODER.decode(data.decode())
    except _BigInt as exc:
        raise _out_of_bounds(kind, f"an integer literal of {len(str(exc))} digits, outside the 64-bit range") from None
    except _NonFinite as exc:
        raise _out_of_bounds(kind, f"the non-finite number {exc}") from None
    except RecursionError:
        raise _out_of_bounds(kind, f"arrays/objects nested deeper than {MAX_DEPTH}") from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise LogVersionError(f"{kind} message is not valid JSON: {exc}") from None
    if not isinstance(payload, dict):
        raise LogVersionError(f"{kind} message is not a JSON object")
    check_bounds(payload, kind)
    return from_dict(kind, payload)
