"""Talk to a recording's tutor socket as a raw peer: send bytes, half-close, read the JSON answer."""

from __future__ import annotations

import json
import socket


def exchange(port: int, data: bytes) -> dict:
    """Send ``data`` to the tutor socket on 127.0.0.1:``port`` and return its one JSON answer."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as conn:
        conn.sendall(data)
        conn.shutdown(socket.SHUT_WR)
        reply = b""
        while chunk := conn.recv(4096):
            reply += chunk
    return json.loads(reply)
