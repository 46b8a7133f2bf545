"""The human tutor: a local socket the recorder listens on, and the client ``mhbp tutor`` uses.

While ``mhbp record … --tutor human`` runs, a server thread listens on 127.0.0.1 (an ephemeral
port) and writes the port and a per-run random token to ``<data_home>/tutor/current.json``
(folder 0700, file 0600). ``mhbp tutor reward +10`` reads that file and sends one JSON message.
The server only parses and queues; the agent loop drains the queue at deterministic points
(between micro-actions) and logs what it applied, so a replay takes tutor input from the log
(:func:`mhbp.run.inputs.inputs_from_log`).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import secrets
import socket
import threading
from pathlib import Path

from mhbp.errors import TutorError
from mhbp.paths import data_home
from mhbp.run.inputs import TutorInput
from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES, TutorRejected, TutorReward, build_message, parse_message

__all__ = ["TutorServer", "send_reward", "tutor_file"]

_READ_TIMEOUT = 2.0


def tutor_file() -> Path:
    """Where a running recording announces its tutor port and token."""
    return data_home() / "tutor" / "current.json"


class TutorServer:
    """Listens on 127.0.0.1 for tutor messages while a recording runs (a context manager)."""

    def __init__(self, run_id: str, *, announce: Path | None = None) -> None:
        self.run_id = run_id
        self.token = secrets.token_urlsafe(32)
        self.announce = announce if announce is not None else tutor_file()
        self._queue: queue.Queue[TutorInput] = queue.Queue()
        self._sock: socket.socket | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.port = 0

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> TutorServer:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.bind(("127.0.0.1", 0))
        sock.listen(8)
        sock.settimeout(0.2)
        self._sock = sock
        self.port = sock.getsockname()[1]
        _write_private_json(self.announce, {"run_id": self.run_id, "host": "127.0.0.1", "port": self.port, "token": self.token, "pid": os.getpid()})
        self._thread = threading.Thread(target=self._serve, name="mhbp-tutor", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self._sock is not None:
            self._sock.close()
        with contextlib.suppress(OSError, ValueError):
            if json.loads(self.announce.read_text()).get("token") == self.token:
                self.announce.unlink()

    def close(self) -> None:
        """Stop accepting messages; what was received stays queued for a last :meth:`poll`."""
        self.stop()

    def __enter__(self) -> TutorServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ------------------------------------------------------------------ agent side
    def poll(self, now_ns: int) -> list[TutorInput]:
        """Everything received since the last poll, in arrival order."""
        out: list[TutorInput] = []
        while True:
            try:
                out.append(self._queue.get_nowait())
            except queue.Empty:
                return out

    # ------------------------------------------------------------------ server thread
    def _serve(self) -> None:
        assert self._sock is not None
        while not self._stop.is_set():
            try:
                conn, _ = self._sock.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            with conn:
                self._handle(conn)

    def _handle(self, conn: socket.socket) -> None:
        try:
            data = _read_message(conn)
            item = parse_message(data, self.token)
        except (TimeoutError, OSError):
            item = TutorRejected("malformed message: connection timed out or broke before the message ended", 0)
        except Exception as exc:  # never let one message stop the server: refuse it instead
            item = TutorRejected(f"malformed message: could not be checked ({type(exc).__name__})", 0)
        self._queue.put(item)
        reply = {"ok": True, "queued": "reward"} if isinstance(item, TutorReward) else {"ok": False, "error": item.reason}
        with contextlib.suppress(OSError):
            conn.sendall((json.dumps(reply) + "\n").encode())


def _read_message(conn: socket.socket) -> bytes:
    """Bytes up to the first newline or EOF, at most one byte past the cap (so oversize is seen)."""
    conn.settimeout(_READ_TIMEOUT)
    buf = bytearray()
    while len(buf) <= MAX_MESSAGE_BYTES:
        chunk = conn.recv(MAX_MESSAGE_BYTES + 1 - len(buf))
        if not chunk:
            break
        buf += chunk
        if b"\n" in chunk:
            return bytes(buf[: buf.index(b"\n")])
    return bytes(buf)


def _write_private_json(path: Path, payload: dict) -> None:
    """Write ``payload`` to ``path`` in a 0700 folder as a 0600 file, atomically."""
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    os.chmod(path.parent, 0o700)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        json.dump(payload, fh)
    os.replace(tmp, path)


# ---------------------------------------------------------------------- client


def send_reward(value: float, note: str = "", *, announce: Path | None = None, timeout: float = 5.0) -> dict:
    """Send one reward to the running recording; returns its reply. Raises :class:`TutorError`."""
    path = announce if announce is not None else tutor_file()
    try:
        info = json.loads(path.read_text(encoding="utf-8"))
        port, token = int(info["port"]), str(info["token"])
    except FileNotFoundError:
        raise TutorError(
            f"no recording is listening for a tutor ({path} does not exist)",
            hint="start one with 'mhbp record baseline --tutor human'",
        ) from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise TutorError(f"cannot read the tutor file {path}: {exc}", hint="restart the recording") from None
    message = build_message(token, value, note)
    if len(message) > MAX_MESSAGE_BYTES:
        raise TutorError(f"message of {len(message)} bytes exceeds {MAX_MESSAGE_BYTES}", hint="shorten --note")
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=timeout) as conn:
            conn.sendall(message)
            conn.shutdown(socket.SHUT_WR)
            reply = _read_message(conn)
    except OSError as exc:
        raise TutorError(
            f"the recording at 127.0.0.1:{port} (run {info.get('run_id', '?')}) does not answer: {exc}",
            hint="it may have ended; start a new one with 'mhbp record … --tutor human'",
        ) from None
    try:
        answer = json.loads(reply or b"{}")
    except json.JSONDecodeError:
        answer = {}
    if not answer.get("ok"):
        raise TutorError(f"the recording refused the message: {answer.get('error', 'no reply')}")
    answer["run_id"] = info.get("run_id")
    return answer
