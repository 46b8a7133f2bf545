"""The human tutor: a local socket the recorder listens on (the client is :mod:`mhbp.run.tutor_client`).

While ``mhbp record … --tutor human`` runs, a server thread listens on 127.0.0.1 (an ephemeral
port) and announces the port and a per-run random token in its own private file
(:mod:`mhbp.run.tutor_announce`). ``mhbp tutor reward +10`` reads that file and sends one JSON
message. The server only parses and queues; the agent loop drains the queue at deterministic
points (between micro-actions) and logs what it applied, so a replay takes tutor input from the
log (:func:`mhbp.run.inputs.inputs_from_log`).

One thread serves every connection at once (``selectors``), so a slow or silent peer delays
nobody: each message must arrive whole within ``MESSAGE_DEADLINE_S`` of its connection (a
deadline per message, not per ``recv``). Every message is answered, an oversized one too (the
server reads up to the limit, answers, and drains the rest so the peer sees the answer, not a
reset). A reward carrying an ``id`` is applied once, however often it is sent. Refused messages
reach the log through :class:`~mhbp.run.tutor_limits.RejectionGate` (a burst, then aggregated).
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import secrets
import selectors
import socket
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from mhbp.run.inputs import TutorInput
from mhbp.run.tutor_announce import tutor_file, write_private_json
from mhbp.run.tutor_client import send_reward
from mhbp.run.tutor_limits import RejectionGate
from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES, TutorRejected, TutorReward, parse_message

__all__ = ["TutorServer", "send_reward", "tutor_file"]

MESSAGE_DEADLINE_S = 2.0
"""A message must arrive whole within this time after its connection was accepted."""
MAX_CONNECTIONS = 256
"""Open connections served at once; beyond that the oldest is answered and closed."""
_DRAIN_BYTES = 1 << 20
"""Bytes read and discarded after an answered message (an oversized one) before the connection is closed."""
_TIMED_OUT = "malformed message: it did not arrive whole within {:g} s of connecting"


@dataclass
class _Conn:
    sock: socket.socket
    deadline: float
    buf: bytearray = field(default_factory=bytearray)
    reply: bytes | None = None
    sent: int = 0
    drained: int = 0
    eof: bool = False
    shut: bool = False
    events: int = selectors.EVENT_READ


class TutorServer:
    """Listens on 127.0.0.1 for tutor messages while a recording runs (a context manager)."""

    def __init__(self, run_id: str, *, announce: Path | None = None) -> None:
        self.run_id = run_id
        self.token = secrets.token_urlsafe(32)
        self.announce = announce if announce is not None else tutor_file(run_id)
        self._queue: queue.Queue[TutorInput] = queue.Queue()
        self._gate = RejectionGate()
        self._applied: set[str] = set()
        self._sock: socket.socket | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._closed = False
        self.port = 0

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> TutorServer:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.bind(("127.0.0.1", 0))
        sock.listen(64)
        sock.setblocking(False)
        self._sock = sock
        self.port = sock.getsockname()[1]
        write_private_json(self.announce, {"run_id": self.run_id, "host": "127.0.0.1", "port": self.port, "token": self.token, "pid": os.getpid()})
        self._thread = threading.Thread(target=self._serve, name="mhbp-tutor", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self._sock is not None:
            self._sock.close()
        self._closed = True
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
        """Everything received since the last poll, in arrival order (refused messages as the gate
        lets them through; after :meth:`close`, also what it still held)."""
        out: list[TutorInput] = []
        while True:
            try:
                out.append(self._queue.get_nowait())
            except queue.Empty:
                break
        held = self._gate.take(final=self._closed)
        if held is not None:
            out.append(held)
        return out

    @property
    def refused(self) -> int:
        """Messages refused so far (logged or not)."""
        return self._gate.refused

    # ------------------------------------------------------------------ server thread
    def _serve(self) -> None:
        assert self._sock is not None
        conns: dict[socket.socket, _Conn] = {}
        with selectors.DefaultSelector() as sel:
            sel.register(self._sock, selectors.EVENT_READ, None)
            try:
                while not self._stop.is_set():
                    for key, mask in sel.select(timeout=0.1):
                        if key.data is None:
                            self._accept(sel, conns)
                        else:
                            self._service(sel, conns, key.data, mask)
                    self._expire(sel, conns)
            finally:
                for conn in list(conns.values()):
                    self._drop(sel, conns, conn)

    def _accept(self, sel: selectors.BaseSelector, conns: dict[socket.socket, _Conn]) -> None:
        assert self._sock is not None
        while True:
            try:
                sock, _ = self._sock.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                return
            sock.setblocking(False)
            if len(conns) >= MAX_CONNECTIONS:  # answer the oldest and let it go
                oldest = min(conns.values(), key=lambda c: c.deadline)
                if oldest.reply is None:
                    self._finish(oldest, TutorRejected("malformed message: too many open connections", len(oldest.buf)))
                self._flush_reply(oldest)
                self._drop(sel, conns, oldest)
            conn = _Conn(sock, time.monotonic() + MESSAGE_DEADLINE_S)
            conns[sock] = conn
            sel.register(sock, selectors.EVENT_READ, conn)

    def _service(self, sel: selectors.BaseSelector, conns: dict[socket.socket, _Conn], conn: _Conn, mask: int) -> None:
        if mask & selectors.EVENT_READ:
            try:
                data = conn.sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                data = None
            except OSError:
                self._drop(sel, conns, conn)
                return
            if data == b"":
                conn.eof = True
            if data is not None and conn.reply is None:
                conn.buf += data
                message = _complete(conn.buf, eof=conn.eof)
                if message is not None:
                    self._finish(conn, self._check(message))
            elif data:
                conn.drained += len(data)  # after the answer (an oversized message): read and discard
                if conn.drained > _DRAIN_BYTES:
                    conn.eof = True
        if conn.reply is not None:
            self._flush_reply(conn)
        self._update(sel, conns, conn)

    def _update(self, sel: selectors.BaseSelector, conns: dict[socket.socket, _Conn], conn: _Conn) -> None:
        """Watch what the connection still needs (reading until EOF, writing the answer), or close it."""
        answered = conn.reply is not None and conn.sent >= len(conn.reply)
        if answered and not conn.shut:
            conn.shut = True
            with contextlib.suppress(OSError):
                conn.sock.shutdown(socket.SHUT_WR)  # the answer is complete: EOF for the peer
        events = (0 if conn.eof else selectors.EVENT_READ) | (0 if answered or conn.reply is None else selectors.EVENT_WRITE)
        if not events or (answered and conn.eof):
            self._drop(sel, conns, conn)
        elif events != conn.events:
            conn.events = events
            sel.modify(conn.sock, events, conn)

    def _expire(self, sel: selectors.BaseSelector, conns: dict[socket.socket, _Conn]) -> None:
        now = time.monotonic()
        for conn in [c for c in conns.values() if now > c.deadline]:
            if conn.reply is None:  # too slow: answer that, with a grace period to read the answer
                self._finish(conn, TutorRejected(_TIMED_OUT.format(MESSAGE_DEADLINE_S), len(conn.buf)))
                conn.deadline = now + MESSAGE_DEADLINE_S
                self._flush_reply(conn)
                self._update(sel, conns, conn)
            else:
                self._drop(sel, conns, conn)

    def _check(self, message: bytes) -> TutorInput:
        try:
            return parse_message(message, self.token)
        except Exception as exc:  # never let one message stop the server: refuse it instead
            return TutorRejected(f"malformed message: could not be checked ({type(exc).__name__})", len(message))

    def _finish(self, conn: _Conn, item: TutorInput) -> None:
        """Apply (queue) or refuse ``item`` and set the connection's answer."""
        if isinstance(item, TutorReward):
            duplicate = bool(item.message_id) and item.message_id in self._applied
            if not duplicate:
                if item.message_id:
                    self._applied.add(item.message_id)
                self._queue.put(item)
            reply: dict = {"ok": True, "queued": "reward"}
            if duplicate:
                reply["duplicate"] = True  # applied once already: this retry changes nothing
        else:
            logged = self._gate.reject(item)
            if logged is not None:
                self._queue.put(logged)
            reply = {"ok": False, "error": item.reason}
        conn.reply = (json.dumps(reply) + "\n").encode()

    @staticmethod
    def _flush_reply(conn: _Conn) -> None:
        assert conn.reply is not None
        with contextlib.suppress(BlockingIOError, InterruptedError, OSError):
            while conn.sent < len(conn.reply):
                conn.sent += conn.sock.send(conn.reply[conn.sent :])

    @staticmethod
    def _drop(sel: selectors.BaseSelector, conns: dict[socket.socket, _Conn], conn: _Conn) -> None:
        conns.pop(conn.sock, None)
        with contextlib.suppress(KeyError, ValueError, OSError):
            sel.unregister(conn.sock)
        with contextlib.suppress(OSError):
            conn.sock.close()


def _complete(buf: bytearray, *, eof: bool) -> bytes | None:
    """The message in ``buf`` once it is whole (up to a newline, or at EOF), or the first cap + 1
    bytes of an oversized one (so it is refused as oversized); None while it is still arriving."""
    end = buf.find(b"\n")
    if 0 <= end <= MAX_MESSAGE_BYTES:
        return bytes(buf[:end])
    if len(buf) > MAX_MESSAGE_BYTES:
        return bytes(buf[: MAX_MESSAGE_BYTES + 1])
    return bytes(buf) if eof else None
