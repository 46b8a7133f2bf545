"""The tutor message: one small JSON object per connection, checked field by field.

``{"token": "<per-run token>", "type": "reward", "value": 10, "note": "well done"}``

Nothing received is evaluated: the bytes are parsed as JSON and every field is type-checked;
anything else is a rejection with a reason that never echoes the message (or the token).
"""

from __future__ import annotations

import hmac
import json
import math
from dataclasses import dataclass

MAX_MESSAGE_BYTES = 4096
"""Largest message the recorder reads; a bigger one is rejected unread."""
MAX_NOTE_CHARS = 200
MAX_ABS_VALUE = 1000.0
"""Largest |reward| a tutor may send."""
_ALLOWED_KEYS = frozenset({"token", "type", "value", "note"})


@dataclass(frozen=True)
class TutorReward:
    """An accepted tutor reward (a penalty when negative)."""

    value: float
    note: str = ""


@dataclass(frozen=True)
class TutorRejected:
    """A refused message: why, and how many bytes it had."""

    reason: str
    size: int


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
    return TutorReward(value=value, note=note)


def build_message(token: str, value: float, note: str = "") -> bytes:
    """The bytes ``mhbp tutor reward`` sends (newline-terminated)."""
    return (json.dumps({"token": token, "type": "reward", "value": value, "note": note}, allow_nan=False) + "\n").encode()
