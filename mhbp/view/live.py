"""``mhbp record … --foxglove``: watch a running recording in Foxglove, live.

:class:`LiveView` is a run-session observer (see :mod:`mhbp.run.session`): it publishes the
same topics as the export (:mod:`mhbp.view.foxglove`) through the Foxglove SDK's WebSocket
server, bound to 127.0.0.1 only. Poses go out at ``fps`` per simulated second (at the first
physics step at or after each frame time; with ``--realtime`` that is ``fps`` per wall second),
every event as it is logged. It reads the controller's ``qpos`` into its own ``MjData`` and
never touches the run, so the log's bytes are the same with or without it.

In Foxglove: Open connection → Foxglove WebSocket → ``ws://127.0.0.1:PORT``, then import
``mhbp/view/foxglove-layout.json``. A human tutor (``--tutor human --realtime``) watches there and
rewards or penalises the body from the view itself: the server has the SDK's client-publish
capability, and a JSON message published on ``/mhbp/tutor/reward`` (the layout's Publish panels:
``{"type": "reward", "value": 10, "note": "…"}``) goes to the recording's tutor socket exactly as
``mhbp tutor reward`` sends one (:class:`ViewTutor`): the same checks (bounds, fields), the same
limits on refusals, logged as ``feedback_given`` or ``input_rejected``, so the run replays exactly.
The answer comes back to Foxglove as a status message.

Like the view itself, publishing needs nothing but a connection to 127.0.0.1:PORT: on a machine
shared with others, whoever can reach the port can watch and tutor (the tutor socket's own token
is added by this process, which may read its announce file).
"""

from __future__ import annotations

import json
import queue
import threading
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from mhbp.errors import MhbpError, ViewError
from mhbp.run.tutor_announce import read_announce, tutor_file
from mhbp.run.tutor_client import exchange
from mhbp.run.tutor_protocol import MAX_MESSAGE_BYTES
from mhbp.view.foxglove import Topics
from mhbp.view.layout import TUTOR_TOPIC
from recorders.events import Event, RunStarted

HOST = "127.0.0.1"
DEFAULT_PORT = 8765
TUTOR_STATUS = "mhbp-tutor"
"""Id of the status message that answers a published reward."""
_ANSWER_S = 5.0


def view_message(data: bytes, token: str) -> bytes:
    """A payload published on :data:`TUTOR_TOPIC` as the tutor protocol's message: a JSON object gets
    the run's token (and ``"type": "reward"`` when it has none); anything else goes as it came, for
    the recording to refuse (and log) with its reason. Only the first bytes past the size limit are
    kept: an oversized payload is refused as such."""
    data = bytes(data[: MAX_MESSAGE_BYTES + 1])
    try:
        payload = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        return data
    if not isinstance(payload, dict):
        return data
    payload.setdefault("type", "reward")
    payload["token"] = token
    try:
        return json.dumps(payload).encode()
    except (ValueError, TypeError, RecursionError):
        return data


class ViewTutor:
    """The Foxglove server's listener for client publishes: rewards on :data:`TUTOR_TOPIC` are
    forwarded, in arrival order and from a thread of their own, to this process's recording once it
    has started (its header names the run and whether a human tutors it)."""

    def __init__(self, announce: Path | None = None) -> None:
        self.announce = announce
        self.server: Any = None
        self.answers: list[dict] = []
        """The recording's answer to each forwarded message (or ``{"ok": False, "error": …}``)."""
        self._channels: dict[tuple[int, int], str] = {}
        self._lock = threading.Lock()
        self._inbox: queue.Queue[bytes | None] = queue.Queue()
        self._run: RunStarted | None = None
        self._started = threading.Event()
        self._thread = threading.Thread(target=self._forward, name="mhbp-view-tutor", daemon=True)
        self._thread.start()

    # ------------------------------------------------------------------ the SDK's callbacks
    def on_client_advertise(self, client: Any, channel: Any) -> None:
        with self._lock:
            self._channels[(client.id, channel.id)] = channel.topic
        if channel.topic != TUTOR_TOPIC:
            self._status(f"channel {channel.topic!r} is ignored: publish rewards on {TUTOR_TOPIC}", ok=False)

    def on_client_unadvertise(self, client: Any, client_channel_id: int) -> None:
        with self._lock:
            self._channels.pop((client.id, client_channel_id), None)

    def on_message_data(self, client: Any, client_channel_id: int, data: bytes) -> None:
        with self._lock:
            topic = self._channels.get((client.id, client_channel_id))
        if topic == TUTOR_TOPIC:
            self._inbox.put(bytes(data[: MAX_MESSAGE_BYTES + 1]))

    # ------------------------------------------------------------------ the recording's side
    def start_run(self, header: RunStarted) -> None:
        """The recording has started (its tutor socket, if any, listens): forward what came and comes."""
        self._run = header
        self._started.set()

    def close(self) -> None:
        self._inbox.put(None)
        self._started.set()
        self._thread.join(timeout=2 * _ANSWER_S)

    def _forward(self) -> None:
        while True:
            data = self._inbox.get()
            if data is None:
                return
            self._started.wait()
            if self._run is None:
                continue  # closed before any run started
            answer = self._send(self._run, data)
            self.answers.append(answer)
            if answer.get("ok"):
                self._status("reward queued for the run" + (" (already applied)" if answer.get("duplicate") else ""), ok=True)
            else:
                self._status(f"refused: {answer.get('error', 'no answer')}", ok=False)

    def _send(self, run: RunStarted, data: bytes) -> dict:
        if run.config.get("tutor", {}).get("kind") != "human":
            return {"ok": False, "error": f"run {run.run_id} takes no tutor input (record it with --tutor human)"}
        try:
            info = read_announce(self.announce if self.announce is not None else tutor_file(run.run_id))
            reply = exchange(int(info["port"]), view_message(data, str(info["token"])), _ANSWER_S)
            answer = json.loads(reply or b"{}")
        except (MhbpError, OSError, ValueError) as exc:
            return {"ok": False, "error": f"the recording does not answer ({exc})"}
        return answer if isinstance(answer, dict) else {"ok": False, "error": "no answer"}

    def _status(self, message: str, *, ok: bool) -> None:
        # deferred: the foxglove SDK only for a live view
        import foxglove

        if self.server is not None:
            level = foxglove.StatusLevel.Info if ok else foxglove.StatusLevel.Warning
            try:
                self.server.publish_status(message, level, TUTOR_STATUS)
            except Exception:  # noqa: BLE001 - a status is a courtesy; the log has the facts
                pass


class LiveView:
    """Serves a run's Foxglove topics on ``ws://127.0.0.1:port`` while it records (``port`` 0: any free port)."""

    def __init__(self, model: mujoco.MjModel, *, port: int = DEFAULT_PORT, fps: float = 30.0, name: str = "mhbp",
                 tutor_announce: Path | None = None) -> None:
        # deferred: the foxglove SDK only for a live view
        import foxglove
        from foxglove.websocket import Capability

        if isinstance(port, bool) or not isinstance(port, int) or not (port == 0 or 1024 <= port <= 65535):
            what = "a privileged port (below 1024)" if isinstance(port, int) and 0 < port < 1024 else "not a TCP port"
            raise ViewError(f"--foxglove-port {port!r} is {what}", hint="use 1024-65535, or 0 for any free port")
        self.context = foxglove.Context()
        self.tutor = ViewTutor(tutor_announce)
        try:
            self.server = foxglove.start_server(name=name, host=HOST, port=port, context=self.context,
                                                capabilities=[Capability.ClientPublish], server_listener=self.tutor,
                                                supported_encodings=["json"])
        except Exception as exc:  # noqa: BLE001 - the SDK reports a busy port as a generic error
            self.tutor.close()
            raise ViewError(f"cannot serve the live Foxglove view on {HOST}:{port}: {exc}",
                            hint="choose another --foxglove-port (0 picks a free one)") from None
        self.tutor.server = self.server
        self.model = model
        self.topics = Topics(self.context, model)
        self._data = mujoco.MjData(model)
        self._period = round(1e9 / fps)
        self._next = 0

    @property
    def port(self) -> int:
        return int(self.server.port)

    @property
    def url(self) -> str:
        return f"ws://{HOST}:{self.port}"

    def on_event(self, index: int, event: Event) -> None:
        if index == 0 and isinstance(event, RunStarted):
            self.tutor.start_run(event)
        self.topics.event(event)

    def on_physics_step(self, controller: Any) -> None:
        t = controller.time_ns
        if t < self._next:
            return
        self._data.qpos[:] = np.asarray(controller.body.data.qpos)
        mujoco.mj_kinematics(self.model, self._data)
        self.topics.pose(self._data, t)
        while self._next <= t:
            self._next += self._period

    def close(self) -> None:
        try:
            self.topics.close()
        finally:
            try:
                self.tutor.close()
            finally:
                self.server.stop()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
