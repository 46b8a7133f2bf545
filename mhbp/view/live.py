"""``mhbp record … --foxglove``: watch a running recording in Foxglove, live.

:class:`LiveView` is a run-session observer (see :mod:`mhbp.run.session`): it publishes the
same topics as the export (:mod:`mhbp.view.foxglove`) through the Foxglove SDK's WebSocket
server, bound to 127.0.0.1 only. Poses go out at ``fps`` per simulated second (at the first
physics step at or after each frame time; with ``--realtime`` that is ``fps`` per wall second),
every event as it is logged. It reads the controller's ``qpos`` into its own ``MjData`` and
never touches the run, so the log's bytes are the same with or without it.

In Foxglove: Open connection → Foxglove WebSocket → ``ws://127.0.0.1:PORT``, then import
``mhbp/view/foxglove-layout.json``. A human tutor (``--tutor human --realtime``) watches there and
rewards with ``mhbp tutor reward``.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from mhbp.errors import ViewError
from recorders.events import Event
from mhbp.view.foxglove import Topics

HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class LiveView:
    """Serves a run's Foxglove topics on ``ws://127.0.0.1:port`` while it records (``port`` 0: any free port)."""

    def __init__(self, model: mujoco.MjModel, *, port: int = DEFAULT_PORT, fps: float = 30.0, name: str = "mhbp") -> None:
        # deferred: the foxglove SDK only for a live view
        import foxglove

        if isinstance(port, bool) or not isinstance(port, int) or not (port == 0 or 1024 <= port <= 65535):
            what = "a privileged port (below 1024)" if isinstance(port, int) and 0 < port < 1024 else "not a TCP port"
            raise ViewError(f"--foxglove-port {port!r} is {what}", hint="use 1024-65535, or 0 for any free port")
        self.context = foxglove.Context()
        try:
            self.server = foxglove.start_server(name=name, host=HOST, port=port, context=self.context)
        except Exception as exc:  # noqa: BLE001 - the SDK reports a busy port as a generic error
            raise ViewError(f"cannot serve the live Foxglove view on {HOST}:{port}: {exc}",
                            hint="choose another --foxglove-port (0 picks a free one)") from None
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
            self.server.stop()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
