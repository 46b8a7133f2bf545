"""The client ``mhbp tutor`` uses: one reward to a running recording, retried safely.

Each reward gets a fresh random message id; when the recording does not answer in time the same
message (same id) is sent again, and the recording applies an id only once, so a retry can never
reward twice.
"""

from __future__ import annotations

import json
import secrets
import socket
import time
from collections.abc import Callable
from pathlib import Path

from mhbp.errors import TutorError
from mhbp.run.tutor_announce import find_announce, read_announce
from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES, build_message

ATTEMPTS = 3
"""Sends of one message before the client gives up."""


def send_reward(value: float, note: str = "", *, announce: Path | None = None, run: str | None = None, timeout: float = 5.0,
                warn: Callable[[str], None] | None = None) -> dict:
    """Send one reward to the running recording (``announce`` file, else the one of run ``run``, else
    the only one listening); returns its reply. Raises :class:`TutorError`."""
    path = announce if announce is not None else find_announce(run, warn=warn)
    info = read_announce(path)
    port, token = int(info["port"]), str(info["token"])
    message = build_message(token, value, note, secrets.token_hex(16))
    if len(message) > MAX_MESSAGE_BYTES:
        raise TutorError(f"message of {len(message)} bytes exceeds {MAX_MESSAGE_BYTES}", hint="shorten --note")
    failure: OSError | None = None
    for attempt in range(ATTEMPTS):
        try:
            reply = exchange(port, message, timeout)
            break
        except OSError as exc:  # refused, reset or timed out: the same message again (same id)
            failure = exc
            if attempt + 1 < ATTEMPTS:
                time.sleep(0.2 * (attempt + 1))
    else:
        raise TutorError(
            f"the recording at 127.0.0.1:{port} (run {info.get('run_id', '?')}) does not answer: {failure}",
            hint="it may have ended; start a new one with 'mhbp record … --tutor human'",
        )
    try:
        answer = json.loads(reply or b"{}")
    except json.JSONDecodeError:
        answer = {}
    if not isinstance(answer, dict) or not answer.get("ok"):
        error = answer.get("error", "no reply") if isinstance(answer, dict) else "no reply"
        raise TutorError(f"the recording refused the message: {error}")
    answer["run_id"] = info.get("run_id")
    return answer


def exchange(port: int, message: bytes, timeout: float) -> bytes:
    """Send ``message`` on a new connection to the recording's tutor socket at ``port`` and read the
    answer (to its newline or EOF) within ``timeout`` (also what the Foxglove view forwards through)."""
    deadline = time.monotonic() + timeout
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as conn:
        conn.sendall(message)
        conn.shutdown(socket.SHUT_WR)
        reply = bytearray()
        while b"\n" not in reply and len(reply) <= MAX_MESSAGE_BYTES:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer in time")
            conn.settimeout(left)
            chunk = conn.recv(4096)
            if not chunk:
                break
            reply += chunk
    return bytes(reply.split(b"\n", 1)[0])
