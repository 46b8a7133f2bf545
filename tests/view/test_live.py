"""``mhbp record … --foxglove``: the live view serves on 127.0.0.1 only, a WebSocket client receives the
advertised channels and body transforms, and the log's bytes are the same as without the view."""

from __future__ import annotations

import asyncio
import base64
import json
import threading
from pathlib import Path

import pytest
import websockets

from mhbp.body import load_body
from mhbp.run.record import record, resolve_config
from mhbp.view.foxglove import JSON_SCHEMAS
from mhbp.view.live import LiveView
from mhbp.view.scene import frame_names
from projections.fingerprint import graph_drop
from tests.harness import run, wait_until
from tests.view.foxglove_read import protobuf_class

TOPICS = {"/tf", "/scene", "/mhbp/log", *JSON_SCHEMAS}


class Client(threading.Thread):
    """A Foxglove WebSocket client: reads the advertised channels, subscribes to /tf, keeps the first transform."""

    def __init__(self, url: str) -> None:
        super().__init__(daemon=True)
        self.url = url
        self.channels: dict[str, dict] = {}
        self.transform: bytes | None = None
        self.error: BaseException | None = None
        self.got = threading.Event()

    def run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # noqa: BLE001 - reported by the test
            self.error = exc
        finally:
            self.got.set()

    async def _main(self) -> None:
        async with websockets.connect(self.url, subprotocols=["foxglove.sdk.v1"]) as ws:
            while "/tf" not in self.channels:
                message = json.loads(await asyncio.wait_for(ws.recv(), 60))
                if message["op"] == "advertise":
                    self.channels.update({c["topic"]: c for c in message["channels"]})
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": self.channels["/tf"]["id"]}]}))
            while self.transform is None:
                message = await asyncio.wait_for(ws.recv(), 120)
                if isinstance(message, bytes) and message[0] == 1:  # message data: op, subscription, log time, payload
                    assert int.from_bytes(message[1:5], "little") == 1
                    self.transform = message[13:]
                elif isinstance(message, str):
                    data = json.loads(message)
                    if data["op"] == "advertise":
                        self.channels.update({c["topic"]: c for c in data["channels"]})


def _listening(port: int) -> set[str]:
    """Local addresses with a TCP socket listening on ``port`` (from /proc/net/tcp and tcp6)."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except FileNotFoundError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            address, hexport = local.split(":")
            if int(hexport, 16) == port and state == "0A":  # LISTEN
                found.add(address)
    return found


def test_live_view_serves_channels_and_transforms_on_loopback_and_leaves_the_log_alone(
    tmp_path, neo4j_driver, neo4j_settings
) -> None:
    config = resolve_config("baseline", sim_seconds=2)
    kw = dict(driver=neo4j_driver, database=neo4j_settings.database, handle_sigint=False, run_id="live-view-test")
    model = load_body(config.body.path).model
    with LiveView(model, port=0) as live:
        assert _listening(live.port) == {"0100007F"}  # 127.0.0.1, and no other address
        client = Client(live.url)
        client.start()
        # until the client has subscribed to /tf (or given up: then its error is the failure)
        wait_until(lambda: live.topics.tf.has_sinks() or not client.is_alive(), "subscription to /tf")
        assert live.topics.tf.has_sinks(), client.error
        watched = record(config, 4, out=tmp_path / "live.mcap", observers=[live], **kw)
        client.got.wait(120)
    assert client.error is None, client.error
    assert TOPICS <= set(client.channels)
    tf = client.channels["/tf"]
    assert (tf["schemaName"], tf["encoding"]) == ("foxglove.FrameTransforms", "protobuf")
    assert client.transform is not None
    cls = protobuf_class(tf["schemaName"], base64.b64decode(tf["schema"]))
    msg = cls.FromString(client.transform)
    assert sorted(x.child_frame_id for x in msg.transforms) == sorted(frame_names(model)[1:])

    plain = record(config, 4, out=tmp_path / "plain.mcap", **kw)
    assert watched.path.read_bytes() == plain.path.read_bytes()
    graph_drop(neo4j_driver, neo4j_settings.database, "live-view-test")


def test_a_busy_port_is_one_clear_error() -> None:
    from mhbp.errors import ViewError

    model = load_body("atlas").model
    with LiveView(model, port=0) as first:
        with pytest.raises(ViewError, match=f"127.0.0.1:{first.port}"):
            LiveView(model, port=first.port)
    with pytest.raises(ViewError, match="not a TCP port"):
        LiveView(model, port=70000)


def test_record_cli_foxglove_flag(tmp_path, run_id, cleanup, neo4j_env) -> None:
    cleanup.append(run_id)
    out = tmp_path / "run.mcap"
    result = run("record", "baseline", "--sim-seconds", "1", "--run-id", run_id, "--foxglove", "--foxglove-port", "0",
                 "-q", "-o", out, env=neo4j_env)
    assert result.code == 0, result.err
    assert "foxglove: live view on ws://127.0.0.1:" in result.out and out.is_file()
