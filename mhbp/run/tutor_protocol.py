"""The tutor message: one small JSON object per connection, checked field by field.

``{"token": "<per-run token>", "type": "reward", "value": 10, "note": "well done", "id": "<message id>"}``

``id`` (optional, chosen by the client: 1–64 letters, digits, ``-`` or ``_``) makes a reward
idempotent: the recorder applies each id once, so a client that got no answer can send the same
message again without rewarding twice.

Nothing received is evaluated: the bytes are parsed as JSON and every field is type-checked;
anything else is a rejection with a reason that never echoes the message (or the token).
"""

from __future__ import annotations

import hmac
import json
import math
import re
from dataclasses import dataclass, field

MAX_MESSAGE_BYTES = 4096
"""Largest message the recorder reads; a bigger one is rejected unread."""
MAX_NOTE_CHARS = 200
MAX_ABS_VALUE = 1000.0
"""Largest |reward| a tutor may send."""
_ALLOWED_KEYS = frozenset({"token", "type", "value", "note", "id"})
_MESSAGE_ID = re.compile(r"^[A-Za-z0-9_-]{1,64}$")


@dataclass(frozen=True)
class TutorReward:
    """An accepted tutor reward (a penalty when negative)."""

    value: float
    note: str = ""
    message_id: str = field(default="", compare=False)
    """The client's id of the message ("" when it sent none); not part of the logged reward."""


@dataclass(frozen=True)
class TutorRejected:
    """A refused message: why, and how many bytes it had; ``count`` > 1 for several refused
    messages aggregated into one (a flood, see :mod:`mhbp.run.tutor_limits`)."""

    reason: str
    size: int
    count: int = 1


def parse_message(data: bytes, token: str) -> TutorReward | TutorRejected:
    """Check one received message against the run's ``token``."""
    size = len(data)
    if size > MAX_MESSAGE_BYTES:
        return TutorRejected(f"oversized message: more than {MAX_MESSAGE_BYTES} bytes", size)
    try:
        payload = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        return TutorRejected("malformed message: not UTF-8", size)
    except json.JSONDecodeError as exc:
        return TutorRejected(f"malformed message: not JSON ({exc.msg} at char {exc.pos})", size)
    except RecursionError:
        return TutorRejected("malformed message: JSON nested too deeply", size)
    if not isinstance(payload, dict):
        return TutorRejected("malformed message: not a JSON object", size)
    sent = payload.get("token")
    if not isinstance(sent, str) or not hmac.compare_digest(sent.encode("utf-8"), token.encode("utf-8")):
        return TutorRejected("unauthenticated message: missing or wrong token", size)
    unknown = sorted(set(payload) - _ALLOWED_KEYS)
    if unknown:
        return TutorRejected(f"malformed message: unknown field(s) {unknown[:5]}", size)
    if payload.get("type") != "reward":
        return TutorRejected("malformed message: 'type' must be \"reward\"", size)
    value = payload.get("value")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return TutorRejected("malformed message: 'value' must be a number", size)
    try:
        value = float(value)
    except OverflowError:  # an integer with hundreds of digits
        value = math.inf
    if not math.isfinite(value) or abs(value) > MAX_ABS_VALUE:
        return TutorRejected(f"malformed message: 'value' must be finite and within ±{MAX_ABS_VALUE:g}", size)
    note = payload.get("note", "")
    if not isinstance(note, str) or len(note) > MAX_NOTE_CHARS or not note.isprintable():
        return TutorRejected(f"malformed message: 'note' must be printable text of at most {MAX_NOTE_CHARS} chars", size)
    message_id = payload.get("id", "")
    if "id" in payload and (not isinstance(message_id, str) or not _MESSAGE_ID.match(message_id)):
        return TutorRejected("malformed message: 'id' must be 1-64 letters, digits, '-' or '_'", size)
    return TutorReward(value=value, note=note, message_id=message_id)


def build_message(token: str, value: float, note: str = "", message_id: str = "") -> bytes:
    """The bytes ``mhbp tutor reward`` sends (newline-terminated); ``message_id`` makes it idempotent."""
    payload = {"token": token, "type": "reward", "value": value, "note": note}
    if message_id:
        payload["id"] = message_id
    return (json.dumps(payload, allow_nan=False) + "\n").encode()
