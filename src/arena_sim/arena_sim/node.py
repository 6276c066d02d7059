"""arena_sim node: the simulated world, publishing what the lab's world would.

- ``/clock``: the simulator is the time source (it runs with ``use_sim_time`` false);
- emulated mocap, stamped with the simulated frame time like a real driver, occluded bodies
  absent: with ``mocap.layout`` "frame", one ``cyborg_msgs/MocapFrame`` of all visible bodies
  per frame on ``mocap.frame_topic``, as a multi-body driver publishes; with "poses", one
  ``geometry_msgs/PoseStamped`` per visible body on ``mocap.topic_pattern``, as vrpn_mocap does;
- ``/arena/truth`` (SwarmState with responsiveness and condition), ``/arena/events``,
  ``/arena/markers`` (static geometry latched once, insects at ``markers_rate`` on the wall clock);
- with ``sensors.enabled``, each backpack's emulated IMU (``imu/<body>``, sensor_msgs/Imu, and
  ``imu/step_speeds``) and UWB ranging rounds (``uwb/ranges``), :mod:`arena_sim.sensors`;
- the simulated radio base station on UDP loopback: the only way stimuli reach the insects.
  The node never reads /swarm/stimulus or /swarm/plans.

With ``start.mocap_subscribers`` above 0 the world holds at t = 0 (nothing published) until every
mocap topic has that many subscribers, so a run is observed and recorded from its first step
(scripts/sim_run.sh asks for the bridge and the recorder). Then simulated time advances at
``real_time_factor`` times wall time: a wall-clock timer steps the
engine until it has caught up (at most ``MAX_STEPS_PER_TICK`` steps a tick, so an overloaded
machine runs slower than asked rather than freezing; the achieved factor is logged).
"""

from __future__ import annotations

import math
import time

import numpy as np
from geometry_msgs.msg import Point, PoseStamped
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu
from visualization_msgs.msg import Marker, MarkerArray

from cyborg_common.mocap_frame import MocapLayout
from cyborg_common.mocap_frame import fill_msg as fill_frame_msg
from cyborg_common.parameter import (
    NON_NEGATIVE,
    POSITIVE,
    Check,
    ParamSpec,
    in_range,
    one_of,
    specs_of,
)
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import (
    ParameterError,
    declare_arena_frame,
    declare_parameters,
    declare_swarm,
)
from cyborg_common.ros.qos import LATCHED, MOCAP, RELIABLE
from cyborg_common.sensing import ImuSample, fill_imu_msg, fill_ranges_msg, fill_speeds_msg
from cyborg_common.stamps import to_parts
from cyborg_common.swarm_state import fill_msg
from cyborg_common.topics import (
    ARENA_EVENTS,
    ARENA_MARKERS,
    ARENA_TRUTH,
    CLOCK,
    IMU,
    STEP_SPEEDS,
    UWB_RANGES,
)
from cyborg_msgs.msg import ArenaEvent, StepSpeeds, SwarmState, UwbRanges
from cyborg_msgs.msg import MocapFrame as MocapFrameMsg

from .base_station import BaseStationParams, UdpBaseStation
from .engine import Event
from .markers import MarkerFactory
from .mocap import MocapFrame, MocapParams
from .model import InsectModel
from .sensors import ImuParams, UwbParams
from .world import DEFAULTS, build_world, step_world

MAX_STEPS_PER_TICK = 50
TICK = 0.01  # s of wall time between attempts to catch up

SPECS = (
    ParamSpec(
        "arena",
        "arena: a name in config/arenas/ (paper, open_field, dense_obstacles) or a YAML path",
    ),
    ParamSpec("seed", "seed of every random draw: the same seed and inputs give the same run"),
    ParamSpec("real_time_factor", "simulated s per wall s", POSITIVE),
    ParamSpec("physics_dt", "s, engine step", POSITIVE),
    ParamSpec(
        "start.mocap_subscribers",
        "hold the world at t = 0 until every mocap topic has this many "
        "subscribers (0: start at once)",
        NON_NEGATIVE,
    ),
    ParamSpec("truth_rate", "Hz of /arena/truth", POSITIVE),
    ParamSpec("markers_rate", "Hz (wall clock) of the insects on /arena/markers", POSITIVE),
    ParamSpec(
        "mocap.layout",
        "'frame': one MocapFrame per frame on mocap.frame_topic; 'poses': a PoseStamped per body "
        "on mocap.topic_pattern",
        one_of(*(m.value for m in MocapLayout)),
    ),
    ParamSpec("mocap.frame_topic", "topic of the MocapFrame messages (layout 'frame')"),
    ParamSpec(
        "mocap.topic_pattern",
        "pose topic per body (layout 'poses'); {body} is the body name",
        Check(lambda v: "{body}" in v, "a string containing {body}"),
    ),
    ParamSpec("mocap.frame_id", "frame of the emulated poses"),
    *specs_of(MocapParams),
    ParamSpec(
        "mocap.scripted_occlusions", "e.g. 'cyborg00@60+6': body, start s, duration s; '' for none"
    ),
    ParamSpec("base_station.host", "UDP address of the simulated base station (loopback only)"),
    ParamSpec("base_station.port", "UDP port", in_range(0, 65535)),
    ParamSpec(
        "base_station.driver_port",
        "UDP port of the radio driver (backpack_radio's udp.local_port) on base_station.host: "
        "the only sender served",
        in_range(1, 65535),
    ),
    *specs_of(BaseStationParams),
    *specs_of(InsectModel),
    ParamSpec("sensors.enabled", "publish the backpacks' emulated IMU and UWB (onboard sensing)"),
    *specs_of(ImuParams),
    *specs_of(UwbParams),
)


class ArenaSim(Node):
    """The simulated world as a node: clock, mocap, truth, events, markers and the base station."""

    def __init__(self) -> None:
        super().__init__("arena_sim")
        self.swarm = declare_swarm(self)
        values = declare_parameters(self, SPECS, DEFAULTS.load())
        try:
            world = build_world(values, self.swarm)
            self.base = UdpBaseStation(
                values["base_station.host"],
                values["base_station.port"],
                world.station,
                values["base_station.driver_port"],
            )
        except (ValueError, OSError) as exc:
            raise ParameterError(str(exc)) from None
        self.arena, self.engine = world.arena, world.engine
        self.rtf = values["real_time_factor"]
        self.frame_id = values["mocap.frame_id"]  # of the emulated mocap
        self.arena_frame = declare_arena_frame(self).name  # of the truth, events and markers
        self.truth_period = 1.0 / values["truth_rate"]
        self._next_truth = 0.0

        self.clock_pub = self.create_publisher(ClockMsg, CLOCK, 10)
        self.layout = MocapLayout(values["mocap.layout"])
        if self.layout is MocapLayout.FRAME:
            self.frame_pub = self.create_publisher(
                MocapFrameMsg, values["mocap.frame_topic"], MOCAP
            )
            self.mocap_pubs = [self.frame_pub]
        else:
            self.pose_pubs = [
                self.create_publisher(
                    PoseStamped, values["mocap.topic_pattern"].format(body=b), MOCAP
                )
                for b in self.swarm.bodies
            ]
            self.mocap_pubs = self.pose_pubs
        self.truth_pub = self.create_publisher(SwarmState, ARENA_TRUTH, RELIABLE)
        self.events_pub = self.create_publisher(ArenaEvent, ARENA_EVENTS, RELIABLE)
        # latched: a late RViz or Foxglove gets the last full picture (static geometry and insects)
        self.markers_pub = self.create_publisher(MarkerArray, ARENA_MARKERS, LATCHED)
        if world.sensors is not None:
            self.imu_pubs = [
                self.create_publisher(Imu, IMU.format(body=b), MOCAP) for b in self.swarm.bodies
            ]
            self.speeds_pub = self.create_publisher(StepSpeeds, STEP_SPEEDS, MOCAP)
            self.ranges_pub = self.create_publisher(UwbRanges, UWB_RANGES, MOCAP)
        self.world = world
        self.marker_factory = MarkerFactory(Marker, MarkerArray, Point, self.arena_frame)
        self._static = self.marker_factory.static(self.arena)
        self.start_subscribers = values["start.mocap_subscribers"]
        self._wall_start: float | None = (
            None  # monotonic s the world started; None while it holds at t = 0
        )
        self._last_report = -math.inf
        self._sim_start = self.engine.t
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(TICK, self._tick, clock=steady)
        # markers are for watching: on the wall clock, whatever the real-time factor
        self.create_timer(1.0 / values["markers_rate"], self._publish_markers, clock=steady)
        self.get_logger().info(
            f"arena {self.arena.name}: {self.swarm.size} insects, seed {values['seed']}, "
            f"x{self.rtf:g} real time, "
            f"base station on udp {values['base_station.host']}:{self.base.port} for the driver at "
            f"port {values['base_station.driver_port']}"
        )

    # --- the loop -------------------------------------------------------------------------------

    def _tick(self) -> None:
        if self._wall_start is None and not self._ready_to_start():
            return
        wall_start = self._wall_start
        assert wall_start is not None  # set once the world is ready to start
        target = self._sim_start + (time.monotonic() - wall_start) * self.rtf
        steps = 0
        while self.engine.t + self.engine.dt <= target + 1e-9 and steps < MAX_STEPS_PER_TICK:
            self._step()
            steps += 1
        now = time.monotonic()
        if now - self._last_report >= 10.0:
            achieved = (self.engine.t - self._sim_start) / (now - wall_start)
            self.get_logger().info(
                f"sim time {self.engine.t:.1f} s, x{achieved:.2f} real time (asked x{self.rtf:g})"
            )
            self._last_report = now

    def _ready_to_start(self) -> bool:
        now = time.monotonic()
        missing = [
            pub.topic_name
            for pub in self.mocap_pubs
            if pub.get_subscription_count() < self.start_subscribers
        ]
        if missing:
            if now - self._last_report >= 5.0:
                self.get_logger().info(
                    f"holding at t = 0: {len(missing)} mocap topics (first {missing[0]}) have "
                    f"fewer than {self.start_subscribers} subscribers"
                )
                self._last_report = now
            return False
        self._wall_start = self._last_report = now
        if self.start_subscribers:
            self.get_logger().info(
                f"world started: every mocap topic has {self.start_subscribers} subscribers"
            )
        return True

    def _step(self) -> None:
        step = step_world(self.world, self.base.poll(self.engine.t))
        result = step.result
        # the step's mocap and sensing before the /clock that ends it: a node acting on a frame
        # does so at the frame's time, not one step later
        for frame in result.mocap:
            self._publish_frame(frame)
        for sample in step.imu:
            self._publish_imu(sample)
        for ranges in step.ranges:
            self.ranges_pub.publish(fill_ranges_msg(UwbRanges(), ranges, self.frame_id))
        clock = ClockMsg()
        clock.clock.sec, clock.clock.nanosec = to_parts(self.engine.t)
        self.clock_pub.publish(clock)
        for event in result.events:
            self.events_pub.publish(self._event_msg(event))
        if self.engine.t >= self._next_truth:
            self._next_truth += self.truth_period
            self.truth_pub.publish(self._truth_msg())

    def _publish_markers(self) -> None:
        if self._wall_start is not None:  # the world runs
            self.markers_pub.publish(self.marker_factory.insects(self._static, self.engine))

    def _publish_frame(self, frame: MocapFrame) -> None:
        if self.layout is MocapLayout.FRAME:
            shown = frame.shown(self.swarm.bodies)
            self.frame_pub.publish(fill_frame_msg(MocapFrameMsg(), shown, self.frame_id))
            return
        for i in np.flatnonzero(frame.visible):
            self.pose_pubs[i].publish(pose_msg(frame, int(i), self.frame_id))

    def _publish_imu(self, sample: ImuSample) -> None:
        for i, pub in enumerate(self.imu_pubs):
            pub.publish(fill_imu_msg(Imu(), sample.reading(i), self.swarm.body_name(i)))
        self.speeds_pub.publish(fill_speeds_msg(StepSpeeds(), sample))

    def _truth_msg(self) -> SwarmState:
        msg = fill_msg(SwarmState(), self.engine.truth())
        msg.header.frame_id = self.arena_frame
        msg.responsiveness = self.engine.responsiveness.astype(np.float32).tolist()
        msg.condition = self.engine.mode.astype(np.uint8).tolist()
        return msg

    def _event_msg(self, event: Event) -> ArenaEvent:
        msg = ArenaEvent(kind=int(event.kind), cyborg_ids=list(event.ids))
        msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(event.time)
        msg.header.frame_id = self.arena_frame
        msg.position.x, msg.position.y = event.position
        return msg

    def destroy_node(self) -> None:
        """Close the base station's socket, then the node."""
        self.base.close()
        super().destroy_node()


def pose_msg(frame: MocapFrame, i: int, frame_id: str) -> PoseStamped:
    """Body ``i`` of a mocap frame as a driver publishes it: stamped with the frame time."""
    msg = PoseStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(frame.stamp)
    msg.header.frame_id = frame_id
    p, q = frame.position[i], frame.orientation[i]
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = (
        float(p[0]),
        float(p[1]),
        float(p[2]),
    )
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = float(q[0]), float(q[1]), float(q[2]), float(q[3])
    return msg


def main() -> None:
    """Run the arena_sim node."""
    main_for(ArenaSim)
