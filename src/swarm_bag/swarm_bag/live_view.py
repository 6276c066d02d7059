"""live_view: the running graph served to Foxglove over its WebSocket protocol (foxglove-sdk), no
C++ bridge needed.

    ros2 run swarm_bag live_view [--ros-args -p port:=8765 -p host:=127.0.0.1]

Every topic of the graph (but /rosout and /parameter_events) is served as it appears: raw CDR
(taken without deserialising), its message definition as a ``ros2msg`` schema. ``/clock`` is the
server's time. The e-stop is a Foxglove service (``/radio/estop``, std_srvs/SetBool, forwarded to
the radio), and ``/swarm/goal`` is a channel a client may publish (CDR or JSON
geometry_msgs/PointStamped; forwarded latched, so the leader and any late joiner get it, at most
``goal_rate`` a second: the latest of a burst wins, the ones it replaced are counted). Refused and
replaced client goals are counted on /diagnostics. The node also publishes
``/swarm/live_metrics`` (cyborg_msgs/SwarmMetrics: degree of autonomy and smallest pair distance
so far, :mod:`swarm_bag.live_metrics`) for the layout's plots.
"""

from __future__ import annotations

import ipaddress
import json
import math
import threading
from functools import partial

import foxglove
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from foxglove.websocket import (
    Capability,
    ClientChannel,
    MessageSchema,
    ServerListener,
    Service,
    ServiceRequest,
    ServiceSchema,
)
from geometry_msgs.msg import Point, PointStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import SetBool
from visualization_msgs.msg import Marker, MarkerArray

from cyborg_common import plan_round
from cyborg_common.arena_frame import goal_refusal
from cyborg_common.config import LEADER_DEFAULTS
from cyborg_common.contract import STEERED_MODES, PlanMode
from cyborg_common.parameter import POSITIVE, ParamSpec, in_range
from cyborg_common.ros.heartbeat import diagnostic_name
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import (
    LiveParameters,
    ParameterError,
    declare_arena_frame,
    declare_parameters,
    declare_swarm,
)
from cyborg_common.ros.qos import GOAL_SUBSCRIPTIONS, LATCHED, RELIABLE
from cyborg_common.stamps import seconds
from cyborg_common.swarm_state import SwarmArrays
from cyborg_common.swarm_state import from_msg as state_from_msg
from cyborg_common.topics import (
    APPLIED,
    CLOCK,
    DIAGNOSTICS,
    ESTOP,
    GOAL,
    LIVE_METRICS,
    LIVE_SCENE,
    PLANS,
    STATE,
)
from cyborg_msgs.msg import PlanRound, Stimulus, SwarmMetrics, SwarmState

from .live_metrics import LIVE_VIEW_DEFAULTS, LiveMetrics
from .ros.discovery import TopicDiscovery, subscription_qos
from .scene import SceneFactory
from .types import typestore

__all__ = ["LiveView", "goal_from_client", "main", "ros2msg_schema"]


SPECS = (
    ParamSpec("host", "address the WebSocket server binds (loopback unless told otherwise)"),
    ParamSpec("port", "TCP port of the WebSocket server", in_range(1, 65535)),
    ParamSpec(
        "metrics_rate", "Hz of /swarm/live_metrics and /swarm/live_scene", POSITIVE, live=True
    ),
    ParamSpec("discovery_period", "s between looks for new topics", POSITIVE),
    ParamSpec(
        "goal_rate",
        "Hz, the most client goals forwarded a second (the latest of a burst wins), so a flood "
        "neither stalls the live view nor makes the leader re-plan for each",
        POSITIVE,
    ),
    ParamSpec("diagnostics_rate", "Hz of the live view's counters on /diagnostics", POSITIVE),
    ParamSpec("service_timeout", "s a forwarded e-stop call may take", POSITIVE),
    ParamSpec(
        "allow_remote_control",
        "whether clients of a live view listening beyond loopback may release the e-stop and "
        "set goals (engaging the e-stop is always allowed)",
    ),
)


def is_loopback(host: str) -> bool:
    """Whether the server's address ``host`` is reachable from this machine only."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:  # a host name: it may resolve beyond this machine
        return False


def ros2msg_schema(msgtype: str) -> foxglove.Schema:
    """A message type's definition as Foxglove's ``ros2msg`` schema (ValueError if unknown)."""
    try:
        definition, _ = typestore().generate_msgdef(msgtype, ros_version=2)
    except Exception as exc:  # rosbags: a type it has no definition of
        raise ValueError(f"no message definition for {msgtype}") from exc
    return foxglove.Schema(name=msgtype, encoding="ros2msg", data=definition.encode())


def goal_from_client(encoding: str, data: bytes, arena_frame: str) -> PointStamped:
    """A client's goal message (CDR or JSON PointStamped, or JSON {x, y}: in ``arena_frame``);
    ValueError if it is not one with a finite point."""
    if encoding == "cdr":
        try:
            goal = deserialize_message(data, PointStamped)
        except Exception as exc:  # rclpy: bytes that are no PointStamped
            raise ValueError(f"not a CDR PointStamped: {exc}") from exc
    elif encoding == "json":
        try:
            obj = json.loads(data)
            point = obj.get("point", obj)
            goal = PointStamped()
            goal.header.frame_id = str(obj.get("header", {}).get("frame_id", arena_frame))
            goal.point.x, goal.point.y = float(point["x"]), float(point["y"])
        except (ValueError, TypeError, KeyError, AttributeError) as exc:
            raise ValueError(f"not a JSON goal: {exc}") from exc
    else:
        raise ValueError(f"unsupported encoding {encoding!r}")
    if not (math.isfinite(goal.point.x) and math.isfinite(goal.point.y)):
        raise ValueError("a goal must be finite")
    return goal


class LiveView(Node):
    """The graph as a Foxglove WebSocket server (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__("live_view")
        swarm = declare_swarm(self)
        self.arena = declare_arena_frame(self)
        values = declare_parameters(self, SPECS, LIVE_VIEW_DEFAULTS.load())
        self.service_timeout = values["service_timeout"]
        # beyond loopback, anyone on the network is a client: they may stop the swarm, no more
        self.remote_locked = not is_loopback(values["host"]) and not values["allow_remote_control"]
        self.metrics = LiveMetrics(list(swarm.ids), swarm.leader_id)
        self.channels: dict[str, foxglove.Channel] = {}
        self.client_channels: dict[tuple[int, int], ClientChannel] = {}
        self.refused_client_messages = 0
        self.forwarded_goals = 0
        self.replaced_goals = 0  # client goals a later one replaced before they were forwarded
        self._pending_goal: PointStamped | None = None  # the latest client goal, not yet sent
        self._lock = threading.Lock()
        # absolute, as clients see them (the live view's namespace is the experiment's)
        self.goal_topic = self.resolve_topic_name(GOAL)
        self.estop_service = self.resolve_service_name(ESTOP)
        self.goal_pub = self.create_publisher(PointStamped, GOAL, LATCHED)
        self.metrics_pub = self.create_publisher(SwarmMetrics, LIVE_METRICS, RELIABLE)
        self.scene_pub = self.create_publisher(MarkerArray, LIVE_SCENE, RELIABLE)
        self.scene = SceneFactory(Marker, MarkerArray, Point, self.arena.name)
        self.state: SwarmArrays | None = None  # the newest, as the scene draws it
        self.targets: dict[int, tuple[float, float]] = {}  # steered cyborgs' plans' targets
        self.goal: tuple[float, float, float] | None = None  # m, x y radius
        self.goal_radius = LEADER_DEFAULTS.load()["goal.radius"]
        self.leader_id = swarm.leader_id
        self.estop = self.create_client(SetBool, ESTOP)
        try:
            self.server = foxglove.start_server(
                name="cyborg swarm",
                host=values["host"],
                port=values["port"],
                capabilities=[Capability.ClientPublish, Capability.Services, Capability.Time],
                supported_encodings=["cdr", "json"],
                server_listener=_Listener(self),
                services=[self._estop_service()],
            )
        except Exception as exc:  # the SDK's own error for a port in use or a bad address
            raise ParameterError(
                f"cannot serve on {values['host']}:{values['port']}: {exc}"
            ) from None
        self.discovery = TopicDiscovery(self)
        self.create_subscription(ClockMsg, CLOCK, self._on_clock, 10)
        self.create_subscription(SwarmState, STATE, self._on_state, RELIABLE)
        self.create_subscription(Stimulus, APPLIED, self._on_applied, RELIABLE)
        self.create_subscription(PlanRound, PLANS, self._on_round, RELIABLE)
        for qos in GOAL_SUBSCRIPTIONS:  # the goal as the leader takes it
            self.create_subscription(PointStamped, GOAL, self._on_goal, qos)
        wall = Clock(clock_type=ClockType.STEADY_TIME)  # discovery must not wait for /clock
        self.create_timer(values["discovery_period"], self._discover, clock=wall)
        self.metrics_timer = self.create_timer(1.0 / values["metrics_rate"], self._publish_metrics)
        self.create_timer(1.0 / values["goal_rate"], self._forward_goal, clock=wall)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        self.create_timer(1.0 / values["diagnostics_rate"], self._publish_diagnostics, clock=wall)
        LiveParameters(self, SPECS, values, lambda v: v["metrics_rate"], self._retime_metrics)
        self._discover()
        self.get_logger().info(
            f"serving the graph to Foxglove on ws://{values['host']}:{values['port']}"
        )

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    # --- ROS to Foxglove ------------------------------------------------------------------------

    def _discover(self) -> None:
        for found in self.discovery.new_topics():
            try:
                schema = ros2msg_schema(found.msgtype)
            except ValueError as exc:
                self.get_logger().warning(f"not serving {found.topic}: {exc}")
                continue
            channel = foxglove.Channel(found.topic, schema=schema, message_encoding="cdr")
            self.channels[found.topic] = channel
            self.create_subscription(
                found.msg_class,
                found.topic,
                partial(self._forward, channel),
                subscription_qos(found.offered),
                raw=True,
            )

    def _forward(self, channel: foxglove.Channel, data: bytes) -> None:
        channel.log(bytes(data), log_time=self._now_ns())

    def _on_clock(self, msg: ClockMsg) -> None:
        self.server.broadcast_time(msg.clock.sec * 1_000_000_000 + msg.clock.nanosec)

    def _on_state(self, msg: SwarmState) -> None:
        try:
            s = state_from_msg(msg)
        except ValueError:
            return  # the bridge's, or the tracker's, business to count
        self.metrics.state(s.stamp, s.x, s.y, s.tracked)
        self.state = s

    def _on_round(self, msg: PlanRound) -> None:
        try:
            plans = plan_round.from_msg(msg)
        except ValueError:
            return  # the tracker's business to count
        for cid, mode, target in plans.targets():
            if mode in STEERED_MODES:
                self.targets[cid] = target
            else:
                self.targets.pop(cid, None)
            if cid == self.leader_id and mode == PlanMode.GO_TO_GOAL:  # its goal
                self.goal = (*target, self.goal_radius)

    def _retime_metrics(self, rate: float) -> None:
        """Publish the metrics and the scene at ``rate`` Hz from now on (``ros2 param set``)."""
        self.destroy_timer(self.metrics_timer)
        self.metrics_timer = self.create_timer(1.0 / rate, self._publish_metrics)

    def _on_goal(self, msg: PointStamped) -> None:
        if goal_refusal(self.arena, msg.point.x, msg.point.y, msg.header.frame_id) is None:
            self.goal = (msg.point.x, msg.point.y, self.goal_radius)

    def _on_applied(self, msg: Stimulus) -> None:
        self.metrics.pulse(seconds(msg.header.stamp), msg.cyborg_id, msg.duration)

    def _publish_metrics(self) -> None:
        if self.metrics.start is None or self.state is None:
            return
        self.scene_pub.publish(
            self.scene.scene(self.state, self.arena.bounds, self.goal, self.targets)
        )
        snap = self.metrics.snapshot(self._now_ns() * 1e-9)
        msg = SwarmMetrics(
            autonomy_leader=snap.autonomy_leader,
            autonomy_followers=snap.autonomy_followers,
            min_pair_distance=snap.min_pair_distance,
            pulses=snap.pulses,
        )
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.id = list(snap.ids)
        msg.autonomy = list(snap.autonomy)
        self.metrics_pub.publish(msg)

    # --- Foxglove to ROS ------------------------------------------------------------------------

    def _estop_service(self) -> Service:
        def schema(name: str, fields: bytes) -> MessageSchema:
            return MessageSchema(
                encoding="cdr", schema=foxglove.Schema(name=name, encoding="ros2msg", data=fields)
            )

        return Service(
            name=self.estop_service,
            schema=ServiceSchema(
                name="std_srvs/srv/SetBool",
                request=schema("std_srvs/srv/SetBool_Request", b"bool data"),
                response=schema("std_srvs/srv/SetBool_Response", b"bool success\nstring message"),
            ),
            handler=self._on_estop_call,
        )

    def _on_estop_call(self, request: ServiceRequest) -> bytes:
        """Forward a client's e-stop call to the radio and return its answer (CDR); an error
        (raised) when the radio does not answer within ``service_timeout``."""
        if request.encoding != "cdr":
            raise ValueError(f"the e-stop takes CDR, not {request.encoding!r}")
        call = deserialize_message(bytes(request.payload), SetBool.Request)
        if not call.data and self.remote_locked:
            self.get_logger().warning("refused a client's e-stop release: remote control is off")
            raise PermissionError(
                "releasing the e-stop from a client needs allow_remote_control on a live view "
                "that listens beyond loopback"
            )
        if not self.estop.wait_for_service(timeout_sec=self.service_timeout):
            raise RuntimeError(f"{self.estop_service} is not served (is backpack_radio running?)")
        done = threading.Event()
        future = self.estop.call_async(call)
        future.add_done_callback(lambda _f: done.set())
        if not done.wait(self.service_timeout):
            raise RuntimeError(
                f"{self.estop_service} did not answer within {self.service_timeout:g} s"
            )
        self.get_logger().warning(f"e-stop {'set' if call.data else 'cleared'} from Foxglove")
        return serialize_message(future.result())

    def client_message(self, client_id: int, channel_id: int, data: bytes) -> None:
        """A message a client published: a goal is forwarded, anything else refused."""
        with self._lock:
            channel = self.client_channels.get((client_id, channel_id))
        try:
            if channel is None or channel.topic != self.goal_topic:
                topic = channel.topic if channel else f"channel {channel_id}"
                raise ValueError(f"clients may publish {self.goal_topic} only, not {topic}")
            if self.remote_locked:
                raise ValueError(
                    "goals from clients need allow_remote_control on a live view "
                    "that listens beyond loopback"
                )
            goal = goal_from_client(channel.encoding, data, self.arena.name)
            refusal = goal_refusal(self.arena, goal.point.x, goal.point.y, goal.header.frame_id)
            if refusal is not None:
                raise ValueError(f"a goal {refusal}")
        except ValueError as exc:
            with self._lock:
                self.refused_client_messages += 1
                refused = self.refused_client_messages
            self.get_logger().warning(
                f"refused a client message: {exc} ({refused} so far)", throttle_duration_sec=5.0
            )
            return
        with self._lock:  # forwarded by the goal timer: the websocket thread only keeps it
            self.replaced_goals += self._pending_goal is not None
            self._pending_goal = goal

    def _forward_goal(self) -> None:
        with self._lock:
            goal, self._pending_goal = self._pending_goal, None
        if goal is None:
            return
        self.forwarded_goals += 1
        goal.header.stamp = self.get_clock().now().to_msg()
        self.goal_pub.publish(goal)
        self.get_logger().info(f"goal ({goal.point.x:.2f}, {goal.point.y:.2f}) m from Foxglove")

    def _publish_diagnostics(self) -> None:
        with self._lock:
            values = {
                "client_goals_forwarded": self.forwarded_goals,
                "client_goals_replaced": self.replaced_goals,
                "client_messages_refused": self.refused_client_messages,
            }
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=diagnostic_name(self, "clients"),
                message=f"{len(self.channels)} topics served",
                hardware_id=self.get_fully_qualified_name(),
                values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
            )
        )
        self.diag_pub.publish(arr)

    def destroy_node(self) -> None:
        """Stop the server, then the node."""
        if getattr(self, "server", None) is not None:
            self.server.stop()
        super().destroy_node()


class _Listener(ServerListener):
    """The server's client events, handed to the node."""

    def __init__(self, view: LiveView):
        self.view = view

    def on_client_advertise(self, client, channel: ClientChannel) -> None:
        with self.view._lock:
            self.view.client_channels[(client.id, channel.id)] = channel

    def on_client_unadvertise(self, client, client_channel_id: int) -> None:
        with self.view._lock:
            self.view.client_channels.pop((client.id, client_channel_id), None)

    def on_message_data(self, client, client_channel_id: int, data: bytes) -> None:
        self.view.client_message(client.id, client_channel_id, data)


def main() -> None:
    """Run the live view."""
    main_for(LiveView)
