"""``mhbp record … --foxglove``: the live view serves on 127.0.0.1 only, a WebSocket client receives the
advertised channels and body transforms, and the log's bytes are the same as without the view; a
client tutors the run from the view (publishing rewards), through the tutor's checks, into the log
and its replay."""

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
from mhbp.view.layout import TUTOR_TOPIC
from mhbp.view.live import LiveView
from mhbp.view.scene import frame_names
from projections.fingerprint import graph_drop
from recorders.events import FeedbackGiven, InputRejected
from recorders.reader import read_events
from tests.harness import free_port, run, spawn, wait_until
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


class Publisher(threading.Thread):
    """A Foxglove WebSocket client that tutors from the view: advertises a channel on the tutor topic,
    publishes ``payloads`` (raw bytes each) and collects what comes back on ``/mhbp/tutor`` and as status."""

    def __init__(self, url: str, payloads: list[bytes], expect: int) -> None:
        super().__init__(daemon=True)
        self.url, self.payloads, self.expect = url, payloads, expect
        self.tutor: list[dict] = []
        self.statuses: list[str] = []
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # noqa: BLE001 - reported by the test
            self.error = exc

    async def _main(self) -> None:
        async with websockets.connect(self.url, subprotocols=["foxglove.sdk.v1"]) as ws:
            channels: dict[str, dict] = {}
            while "/mhbp/tutor" not in channels:
                message = json.loads(await asyncio.wait_for(ws.recv(), 60))
                if message["op"] == "serverInfo":
                    assert "clientPublish" in message["capabilities"] and "json" in message["supportedEncodings"]
                elif message["op"] == "advertise":
                    channels.update({c["topic"]: c for c in message["channels"]})
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 3, "channelId": channels["/mhbp/tutor"]["id"]}]}))
            await ws.send(json.dumps({"op": "advertise", "channels": [
                {"id": 5, "topic": TUTOR_TOPIC, "encoding": "json", "schemaName": "mhbp.TutorReward"}]}))
            for payload in self.payloads:
                await ws.send(b"\x01" + (5).to_bytes(4, "little") + payload)  # client message data on channel 5
            while len(self.tutor) < self.expect:
                message = await asyncio.wait_for(ws.recv(), 120)
                if isinstance(message, bytes) and message[0] == 1 and int.from_bytes(message[1:5], "little") == 3:
                    self.tutor.append(json.loads(message[13:]))  # op, subscription, log time, payload
                elif isinstance(message, str) and json.loads(message)["op"] == "status":
                    self.statuses.append(json.loads(message)["message"])


def test_a_reward_published_from_foxglove_reaches_the_log_and_replays(tmp_path, neo4j_settings, neo4j_driver, neo4j_env) -> None:
    """'record --foxglove --tutor human --realtime' (a real process); a WebSocket client publishes a
    reward, a payload that is not JSON and one with a bad value on the tutor topic: the reward is
    applied and logged, both others refused and logged, the run goes on, and the log replays exactly."""
    home, out, port = tmp_path / "home", tmp_path / "tutored.mcap", free_port()
    good = json.dumps({"type": "reward", "value": 7, "note": "from the view"}).encode()
    payloads = [good, b"well done!", json.dumps({"value": "ten"}).encode()]
    run_id = None
    with spawn("record", "baseline", "--tutor", "human", "--realtime", "--foxglove", "--foxglove-port", port,
               "--sim-seconds", "300", "--seed", "4343", "-q", "-o", out, cwd=tmp_path,
               env={**neo4j_env, "XDG_DATA_HOME": str(home)}) as child:
        try:
            announced = home / "mhbp" / "tutor"
            child.wait_for(lambda: announced.is_dir() and any(announced.glob("*.json")), "announce file (the run has started)")
            run_id = json.loads(next(announced.glob("*.json")).read_text())["run_id"]
            publisher = Publisher(f"ws://127.0.0.1:{port}", payloads, expect=3)
            publisher.start()
            child.wait_for(lambda: not publisher.is_alive(), "the reward and both refusals back on /mhbp/tutor")
            assert publisher.error is None, publisher.error
            assert child.proc.poll() is None, "the recording runs on after the malformed publishes"
            child.interrupt()
            done = child.finish()
        finally:
            child.kill()
            child.finish()
            if run_id is not None:
                graph_drop(neo4j_driver, neo4j_settings.database, run_id)
    assert done.code == 130 and "Traceback" not in done.err, done.err
    assert [(t["rejected"], t["value"]) for t in publisher.tutor] == [(0, 7.0), (1, 0.0), (1, 0.0)], publisher.tutor
    assert "reward queued for the run" in publisher.statuses and any("refused: malformed" in s for s in publisher.statuses)

    events, status = read_events(out)
    assert status.complete and status.ended == "interrupted"
    assert [(e.value, e.note) for e in events if isinstance(e, FeedbackGiven) and e.source == "tutor"] == [(7.0, "from the view")]
    reasons = [e.reason for e in events if isinstance(e, InputRejected)]
    assert len(reasons) == 2 and "not JSON" in reasons[0] and "'value' must be a number" in reasons[1], reasons
    replayed = run("replay", out, env=neo4j_env)
    assert replayed.code == 0 and f"match         all {len(events)} events equal the log's" in replayed.out, replayed.output
