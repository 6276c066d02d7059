"""swarm_bag's live_view with a real websocket client (subprotocol foxglove.sdk.v1), as Foxglove
connects: channels advertised with ros2msg schemas, a subscription decoded with the schema it was
given, the e-stop called through it, a goal published through it."""

from __future__ import annotations

import json
import signal
import socket
import struct
import threading
import time
from contextlib import ExitStack
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from rclpy.serialization import deserialize_message, serialize_message
from std_srvs.srv import SetBool
from websockets.sync.client import connect

from cyborg_common.radio_protocol import StimulusBatch
from cyborg_common.ros.qos import GOAL_HISTORY, LATCHED, RELIABLE
from cyborg_msgs.msg import BackpackStatus, Stimulus
from cyborg_test_common import FIXTURES
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.mocap_feed import MocapFeed
from cyborg_test_common.pty_peer import PtyPeer
from swarm_bag.bag import Bag

pytestmark = pytest.mark.graph
TALKER = FIXTURES / "talker.py"
SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA, TIME, SERVICE_CALL_RESPONSE = 1, 2, 3  # server binary opcodes
CLIENT_MESSAGE_DATA, SERVICE_CALL_REQUEST = 1, 2  # client binary opcodes


def free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def log_tails(run: Path, chars: int = 1500) -> str:
    """The end of each log file of a run."""
    return "\n".join(
        f"--- {log.name}\n{log.read_text(errors='replace')[-chars:]}"
        for log in sorted(run.glob("logs/*"))
    )


def schema_of(channel: dict) -> Schema:
    """The schema a channel was advertised with, as the ROS 2 decoder takes it."""
    return Schema(
        id=0,
        name=channel["schemaName"],
        encoding=channel["schemaEncoding"],
        data=channel["schema"].encode(),
    )


class FoxgloveClient:
    """The protocol's client side, enough for the tests: JSON ops and binary frames."""

    def __init__(self, port: int):
        self._stack = ExitStack()
        self.ws = wait_until(lambda: self._connect(port), 60, "the live view's server")
        self.channels: dict[str, dict] = {}
        self.services: dict[str, dict] = {}
        self.subscriptions: dict[int, int] = {}  # subscription id -> channel id

    def _connect(self, port: int):
        try:
            return self._stack.enter_context(
                connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], open_timeout=5)
            )
        except OSError:
            return None

    def receive(self, timeout: float = 5.0):
        """The next frame: a JSON op (dict) or binary (bytes); JSON ops update what is known."""
        frame = self.ws.recv(timeout=timeout)
        if isinstance(frame, bytes):
            return frame
        op = json.loads(frame)
        if op["op"] == "advertise":
            self.channels.update({c["topic"]: c for c in op["channels"]})
        elif op["op"] == "advertiseServices":
            self.services.update({s["name"]: s for s in op["services"]})
        elif op["op"] == "status" and "unknown channel" in op.get("message", "").lower():
            # foxglove-sdk 0.30 can take a subscription sent right after a channel's advertise
            # before it has the channel for this client (seen on a loaded machine: "attempted to
            # subscribe to unknown channel", and its status "Unknown channel ID: 29" to the
            # client); a client then subscribes again, as Foxglove would
            unknown = op["message"].rsplit(":", 1)[-1].strip()
            for sub_id, channel_id in self.subscriptions.items():
                if str(channel_id) == unknown:
                    time.sleep(0.2)  # give the server the moment it lacked
                    self._send_subscribe(sub_id, channel_id)
        return op

    def until(self, condition, timeout: float, what: str):
        """Receive until ``condition(frame)`` holds; that frame."""
        return wait_until(
            lambda: (f := self._next()) is not None and condition(f) and f, timeout, what, poll=0
        )

    def _next(self):
        try:
            return self.receive(timeout=0.5)
        except TimeoutError:
            return None

    def advertised(
        self, topics: tuple[str, ...] = (), timeout: float = 60, services: tuple[str, ...] = ()
    ) -> None:
        """Receive until every one of ``topics`` and ``services`` has been advertised. What is
        known is looked at before each receive: an advertisement already received while waiting
        for another must not wait for a further frame (a run without /clock sends none)."""

        def missing() -> list[str]:
            return [t for t in topics if t not in self.channels] + [
                s for s in services if s not in self.services
            ]

        def all_known() -> bool:
            if missing():
                self._next()
            return not missing()

        wait_until(all_known, timeout, "advertised: " + ", ".join(topics + services), poll=0)

    def subscribe(self, subscription: int, channel_id: int) -> None:
        self.subscriptions[subscription] = channel_id
        self._send_subscribe(subscription, channel_id)

    def _send_subscribe(self, subscription: int, channel_id: int) -> None:
        op = {"op": "subscribe", "subscriptions": [{"id": subscription, "channelId": channel_id}]}
        self.ws.send(json.dumps(op))

    def close(self) -> None:
        self._stack.close()


def test_the_graph_is_served_and_a_subscription_decodes_with_its_schema(graph):
    port = free_tcp_port()
    graph.run_python(TALKER, "--ros-args", "-p", "rate:=20.0")
    graph.run("swarm_bag", "live_view", "--ros-args", "-p", f"port:={port}")
    client = FoxgloveClient(port)
    try:
        assert client.ws.subprotocol == SUBPROTOCOL
        client.advertised(("/swarm/state",), 30)
        channel = client.channels["/swarm/state"]
        assert (channel["encoding"], channel["schemaEncoding"], channel["schemaName"]) == (
            "cdr",
            "ros2msg",
            "cyborg_msgs/msg/SwarmState",
        )
        client.subscribe(1, channel["id"])
        frame = client.until(
            lambda f: isinstance(f, bytes) and f[0] == MESSAGE_DATA, 20, "a /swarm/state message"
        )
        subscription, _log_time = struct.unpack_from("<IQ", frame, 1)
        schema = schema_of(channel)
        state = DecoderFactory().decoder_for("cdr", schema)(frame[13:])
        assert subscription == 1 and len(state.x) == 20
        assert state.x[7] == pytest.approx(0.7) and state.header.frame_id.startswith("seq")

        # the live metrics are served too: the talker's cyborgs are 0.1 m apart
        client.advertised(("/swarm/live_metrics",), 30)
        metrics = client.channels["/swarm/live_metrics"]
        client.subscribe(2, metrics["id"])
        frame = client.until(
            lambda f: isinstance(f, bytes) and struct.unpack_from("<I", f, 1)[0] == 2,
            20,
            "a /swarm/live_metrics message",
        )
        schema = schema_of(metrics)
        decoded = DecoderFactory().decoder_for("cdr", schema)(frame[13:])
        assert decoded.min_pair_distance == pytest.approx(0.1) and len(decoded.autonomy) == 20
    finally:
        client.close()


def test_the_estop_and_the_goal_go_through_the_live_view(graph, probe):
    port = free_tcp_port()
    status = probe.subscribe("/radio/status", BackpackStatus, RELIABLE)
    goals = probe.subscribe("/swarm/goal", PointStamped, LATCHED)
    graph.run(
        "backpack_radio", "backpack_radio", "--ros-args", "-p", "transport:=dry_run"
    ).wait_for_output("radio over", 60)
    view = graph.run("swarm_bag", "live_view", "--ros-args", "-p", f"port:={port}")
    client = FoxgloveClient(port)
    try:
        client.advertised(services=("/radio/estop",), timeout=30)
        service = client.services["/radio/estop"]
        request = serialize_message(SetBool.Request(data=True))
        client.ws.send(
            struct.pack("<BIII", SERVICE_CALL_REQUEST, service["id"], 41, 3) + b"cdr" + request
        )
        frame = client.until(
            lambda f: isinstance(f, bytes) and f[0] == SERVICE_CALL_RESPONSE, 20, "its answer"
        )
        service_id, call_id, n = struct.unpack_from("<III", frame, 1)
        encoding = frame[13 : 13 + n].decode()
        answer = deserialize_message(frame[13 + n :], SetBool.Response)
        assert (service_id, call_id, encoding) == (service["id"], 41, "cdr") and answer.success
        wait_until(lambda: status and status[-1].estop, 20, "the radio in e-stop")

        # a goal published by the client reaches ROS, latched
        advertise_goal_channel(client)
        # goals off the field (the paper's 3.5 m square) or in the mocap's frame are refused,
        # then a good one is taken (in the arena frame, as a goal without a header is)
        for x, y, frame in (
            (1e308, 1e308, "arena"),
            (-50.0, 2.0, "arena"),
            (2.0, 999.0, "arena"),
            (2.0, 2.0, "world"),
            (2.5, 1.25, "arena"),
        ):
            goal = json.dumps({"header": {"frame_id": frame}, "point": {"x": x, "y": y}})
            client.ws.send(struct.pack("<BI", CLIENT_MESSAGE_DATA, GOAL_CHANNEL) + goal.encode())
        wait_until(lambda: goals, 20, "the goal on /swarm/goal")
        assert [(g.point.x, g.point.y, g.header.frame_id) for g in goals] == [(2.5, 1.25, "arena")]
        view.wait_for_output("outside the field", 10)
    finally:
        client.close()


GOAL_CHANNEL = 7  # the id a client advertises its /swarm/goal channel under


def advertise_goal_channel(client: FoxgloveClient) -> None:
    """The client advertises a JSON /swarm/goal channel, as Foxglove's publish panel does."""
    channel = {
        "id": GOAL_CHANNEL,
        "topic": "/swarm/goal",
        "encoding": "json",
        "schemaName": "geometry_msgs/msg/PointStamped",
    }
    client.ws.send(json.dumps({"op": "advertise", "channels": [channel]}))


def send_goal(client: FoxgloveClient, x: float, y: float) -> None:
    goal = json.dumps({"point": {"x": x, "y": y}})
    client.ws.send(struct.pack("<BI", CLIENT_MESSAGE_DATA, GOAL_CHANNEL) + goal.encode())


def counters_of(diagnostics: list, status: str) -> dict[str, int] | None:
    """The newest counters the status ``status`` reported on /diagnostics, if any."""
    for arr in reversed(list(diagnostics)):
        for st in arr.status:
            if st.name == status:
                return {kv.key: int(kv.value) for kv in st.values}
    return None


def test_a_goal_flood_and_40_more_connections_stall_neither_the_view_nor_the_leader(graph, probe):
    port = free_tcp_port()
    diagnostics = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    in_force = probe.subscribe("/swarm/goal_in_force", PointStamped, GOAL_HISTORY)
    graph.run_python(TALKER, "--ros-args", "-p", "rate:=20.0")
    leader = graph.run("tgi_planner", "leader_planner")
    graph.run("swarm_bag", "live_view", "--ros-args", "-p", f"port:={port}")
    watcher, flooder = FoxgloveClient(port), FoxgloveClient(port)
    extra: list[FoxgloveClient] = []
    arrivals: list[float] = []  # monotonic s of each /swarm/state the watcher received
    watching = threading.Event()
    try:
        watcher.advertised(("/swarm/state",), 30)
        watcher.subscribe(1, watcher.channels["/swarm/state"]["id"])

        def watch() -> None:
            while not watching.is_set():
                f = watcher._next()
                if isinstance(f, bytes) and f[0] == MESSAGE_DATA:
                    arrivals.append(time.monotonic())

        thread = threading.Thread(target=watch, daemon=True)
        thread.start()
        wait_until(lambda: len(arrivals) >= 10, 30, "the watcher's first states")
        advertise_goal_channel(flooder)
        leader.wait_for_output("leading to", 60)
        start = time.monotonic()
        sent = [(0.5 + 2.5 * k / 4000, 0.5 + (k % 50) * 0.05) for k in range(4000)]
        for k, (x, y) in enumerate(sent):
            send_goal(flooder, x, y)
            if k % 4 == 0:
                send_goal(flooder, x, 99.0)  # off the field: refused
            if k % 100 == 0:
                extra.append(FoxgloveClient(port))
        flooded = time.monotonic() - start
        # the latest goal wins, and the leader took it
        wait_until(
            lambda: in_force and (in_force[-1].point.x, in_force[-1].point.y) == sent[-1],
            30,
            "the flood's last goal in force",
        )
        status = "live_view: clients"
        counted = wait_until(
            lambda: (
                (c := counters_of(diagnostics, status))
                and c["client_goals_forwarded"] + c["client_goals_replaced"] == len(sent)
                and c
            ),
            30,
            "every client goal counted on /diagnostics",
        )
        assert counted["client_messages_refused"] == 1000
        elapsed = time.monotonic() - start
        # the leader re-planned for a few goals a second (goal_rate 2 Hz), not for each
        assert 1 <= leader.output().count("new goal") <= 2.0 * elapsed + 3
        # the watcher kept receiving the graph's topics throughout (the talker's 20 Hz)
        watching.set()
        thread.join(timeout=5)
        during = [t for t in arrivals if start <= t <= start + flooded + 1.0]
        gaps = np.diff([start, *during, start + flooded + 1.0])
        assert len(extra) == 40 and gaps.max() < 1.5, (flooded, gaps.max())
    finally:
        watching.set()
        for client in (watcher, flooder, *extra):
            client.close()


def call_estop(client: FoxgloveClient, on: bool, call_id: int):
    """The e-stop set or released through the client; the answer (bytes) or failure (dict)."""
    service = client.services["/radio/estop"]
    request = serialize_message(SetBool.Request(data=on))
    client.ws.send(
        struct.pack("<BIII", SERVICE_CALL_REQUEST, service["id"], call_id, 3) + b"cdr" + request
    )
    return client.until(
        lambda f: (
            (isinstance(f, bytes) and f[0] == SERVICE_CALL_RESPONSE)
            or (isinstance(f, dict) and f.get("op") == "serviceCallFailure")
        ),
        20,
        f"the answer to call {call_id}",
    )


def test_a_live_view_beyond_loopback_lets_clients_stop_the_swarm_and_nothing_more(graph, probe):
    port = free_tcp_port()
    status = probe.subscribe("/radio/status", BackpackStatus, RELIABLE)
    goals = probe.subscribe("/swarm/goal", PointStamped, LATCHED)
    graph.run(
        "backpack_radio", "backpack_radio", "--ros-args", "-p", "transport:=dry_run"
    ).wait_for_output("radio over", 60)
    args = ("--ros-args", "-p", f"port:={port}", "-p", "host:=0.0.0.0")
    view = graph.run("swarm_bag", "live_view", *args)
    client = FoxgloveClient(port)
    try:
        client.advertised(services=("/radio/estop",), timeout=30)
        assert isinstance(call_estop(client, True, 1), bytes)  # engaging: always
        wait_until(lambda: status and status[-1].estop, 20, "the radio in e-stop")
        refused = call_estop(client, False, 2)
        assert isinstance(refused, dict) and "allow_remote_control" in refused["message"]
        advertise = {
            "op": "advertise",
            "channels": [
                {
                    "id": 7,
                    "topic": "/swarm/goal",
                    "encoding": "json",
                    "schemaName": "geometry_msgs/msg/PointStamped",
                }
            ],
        }
        client.ws.send(json.dumps(advertise))
        goal = json.dumps({"point": {"x": 2.0, "y": 2.0}})  # on the field, but remote
        client.ws.send(struct.pack("<BI", CLIENT_MESSAGE_DATA, 7) + goal.encode())
        view.wait_for_output("goals from clients need allow_remote_control", 20)
        assert status[-1].estop and not goals  # still stopped, no goal sent
    finally:
        client.close()


@pytest.mark.long
def test_sim_run_live_serves_the_run_with_the_simulated_clock(graph, tmp_path):
    port = free_tcp_port()
    run = graph.run(
        "swarm_experiment",
        "sim_run",
        *("--cyborgs", "5", "--duration", "40", "--rate", "2", "--quiet"),
        *("--out", str(tmp_path / "run"), "--live", str(port)),
    )
    client = FoxgloveClient(port)
    try:
        client.advertised(("/swarm/state", "/arena/markers", "/radio/applied"), 60)
        times = []
        client.until(
            lambda f: (
                isinstance(f, bytes)
                and f[0] == TIME
                and times.append(struct.unpack_from("<Q", f, 1)[0]) is None
                and len(times) >= 5
            ),
            60,
            "the simulated clock as the server's time",
        )
        assert times == sorted(times) and 0 < times[-1] * 1e-9 < 100  # sim s, not wall time
    finally:
        client.close()
    assert run.wait(timeout=120) == 0
    assert (tmp_path / "run" / "report" / "metrics.json").exists()


def test_real_run_live_serves_the_lab_run_until_ctrl_c(graph, probe, tmp_path):
    """The stand-in lab: a vrpn-style mocap feed, a base station on a pseudo-terminal."""
    port = free_tcp_port()
    station = PtyPeer(tmp_path / "ttyBASE")
    radio = tmp_path / "radio.yaml"
    serial = {"transport": "serial", "serial": {"port": str(station.link), "baud": 115200}}
    radio.write_text(yaml.safe_dump({"backpack_radio": {"ros__parameters": serial}}))
    feed = MocapFeed(probe, "/vrpn_mocap/{body}/pose")
    applied = probe.subscribe("/radio/applied", Stimulus, RELIABLE)
    try:
        run = graph.run(
            "swarm_experiment",
            "real_run",
            *("--radio-params", str(radio), "--out", str(tmp_path / "run"), "--live", str(port)),
        )
        client = FoxgloveClient(port)
        try:
            client.advertised(
                ("/swarm/state", "/vrpn_mocap/cyborg00/pose", "/swarm/plans"),
                60,
                services=("/radio/estop",),
            )
            # the lab run's states are served, for a while: by then the recorder has them too
            client.subscribe(1, client.channels["/swarm/state"]["id"])
            states = []
            try:
                client.until(
                    lambda f: (
                        isinstance(f, bytes)
                        and f[0] == MESSAGE_DATA
                        and states.append(f) is None
                        and len(states) >= 30
                    ),
                    60,
                    "30 /swarm/state messages",
                )
            except TimeoutError as exc:  # say what the run's nodes said (their logs go to files)
                raise TimeoutError(
                    f"{exc} ({len(states)} came)\n{log_tails(tmp_path / 'run')}"
                ) from exc
            # the 3D scene of the lab run's estimates: the field, the goal, the cyborgs, targets
            client.advertised(("/swarm/live_scene",), 30)
            scene_channel = client.channels["/swarm/live_scene"]
            client.subscribe(2, scene_channel["id"])
            decode = DecoderFactory().decoder_for("cdr", schema_of(scene_channel))

            def scene(f) -> dict[str, list] | None:  # its markers by namespace, once a goal's in
                if not (isinstance(f, bytes) and f[0] == MESSAGE_DATA):
                    return None
                if struct.unpack_from("<I", f, 1)[0] != 2:
                    return None
                by_ns: dict[str, list] = {}
                for marker in decode(f[13:]).markers:
                    by_ns.setdefault(marker.ns, []).append(marker)
                return by_ns if "goal" in by_ns else None  # the leader's first plan gives it

            frame = client.until(lambda f: scene(f) is not None, 30, "a scene with the goal")
            by_ns = scene(frame)
            assert by_ns is not None and set(by_ns) == {"field", "goal", "cyborgs", "targets"}
            assert len(by_ns["cyborgs"]) == 20 and by_ns["goal"][0].scale.x > 0
            # in the arena frame, named as /swarm/state names it
            assert {m.header.frame_id for ms in by_ns.values() for m in ms} == {"arena"}
        finally:
            client.close()
        # a pulse acknowledged over the serial line before the run is stopped (on a loaded
        # machine the first ones come late)
        wait_until(lambda: applied, 60, "a pulse applied")
        run.signal(signal.SIGINT)  # Ctrl-C: the graph stops, the run is reported
        assert run.wait(timeout=60) == 0, run.output()[-2000:]
    finally:
        feed.close()
        station.vanish()
    assert (tmp_path / "run" / "report" / "metrics.json").exists()
    # the backpacks were commanded over the serial line, and the bag has what was applied
    assert any(isinstance(f.body, StimulusBatch) for f in station.frames)
    assert Bag(tmp_path / "run" / "bag").topics["/radio/applied"].count > 0
