"""mocap_bridge node: mocap in, /swarm/state and /diagnostics out.

    ros2 run mocap_bridge mocap_bridge --ros-args --params-file config/mocap_vrpn.yaml

Input ``frame``: one cyborg_msgs/MocapFrame per frame on ``frame_topic`` (arena_sim, multi-body
drivers); a frame whose arrays do not match its body names is dropped whole and counted. Input
``poses``: one PoseStamped subscription per body on ``topic_pattern`` (vrpn_mocap, Vicon).

Publishes at ``publish_rate`` or, with ``publish_on_frame``, once per mocap frame: as each
MocapFrame arrives, or, from per-body poses, once a round of them is complete
(:mod:`.pose_rounds`: every tracked body reported, in phase or not).
"""

from __future__ import annotations

import math
import re
from functools import partial
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from rclpy.node import Node

from cyborg_common.mocap_frame import MocapLayout, pose_of
from cyborg_common.mocap_frame import from_msg as frame_from_msg
from cyborg_common.parameter import POSITIVE, Check, ParamSpec, one_of, specs_of
from cyborg_common.ros.heartbeat import diagnostic_name
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import (
    ParameterError,
    declare_arena_frame,
    declare_parameters,
    declare_swarm,
)
from cyborg_common.ros.qos import MOCAP, RELIABLE
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import fill_msg
from cyborg_common.topics import DIAGNOSTICS, STATE
from cyborg_msgs.msg import MocapFrame, SwarmState

from .estimator import DEFAULTS, BridgeParams, Rejection, SwarmEstimator, estimator_from_values
from .pose_rounds import PoseRounds

SPECS = (
    ParamSpec(
        "input",
        "'frame': MocapFrame messages on frame_topic; 'poses': a PoseStamped per body",
        one_of(*(m.value for m in MocapLayout)),
    ),
    ParamSpec("frame_topic", "topic of the MocapFrame messages (input 'frame')"),
    ParamSpec(
        "topic_pattern",
        "pose topic of each rigid body (input 'poses'); {body} is replaced by the body name",
        Check(lambda v: "{body}" in v, "a string containing {body}"),
    ),
    ParamSpec(
        "frame_id",
        "frame_id the mocap poses carry (the mocap's world frame; poses in another are refused); "
        "/swarm/state is in the arena frame, arena_frame.name",
    ),
    ParamSpec("publish_rate", "Hz, swarm state rate when publish_on_frame is false", POSITIVE),
    ParamSpec("publish_on_frame", "publish once per mocap frame instead of at publish_rate"),
    *specs_of(BridgeParams),
    ParamSpec(
        "expected_rate",
        "Hz, [min, max] band of each body's mocap rate; outside it is a warning",
        Check(lambda v: len(v) == 2 and 0 <= v[0] <= v[1], "[min, max] with 0 <= min <= max"),
    ),
    ParamSpec("diagnostics_rate", "Hz of /diagnostics", POSITIVE),
)
WARN_EVERY = 5.0  # s between warnings for one body and reason


def _nothing() -> None:
    """No state is due by the round (the bridge publishes at publish_rate instead)."""


def declare_bridge(node: Node) -> tuple[SwarmDefinition, SwarmEstimator, dict[str, Any]]:
    """The bridge's parameters declared on ``node`` (the bridge, or the pre-flight check that
    judges a feed as the bridge would): the swarm, the estimator and the values."""
    swarm = declare_swarm(node)
    arena = declare_arena_frame(node)
    values = declare_parameters(node, SPECS, DEFAULTS.load())
    try:
        return swarm, estimator_from_values(values, swarm, arena), values
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


class MocapBridge(Node):
    """The bridge as a node: pose topics in, /swarm/state and /diagnostics out."""

    def __init__(self) -> None:
        super().__init__("mocap_bridge")
        self.swarm, self.estimator, values = declare_bridge(self)
        self.expected_rate = tuple(values["expected_rate"])
        self.layout = MocapLayout(values["input"])
        self.pattern = values["topic_pattern"]
        self.on_frame = values["publish_on_frame"]
        self.malformed_frames = 0
        self._last_warned: dict[tuple[str, str], float] = {}
        self.rounds = PoseRounds(self.swarm.size)

        self.state_pub = self.create_publisher(SwarmState, STATE, RELIABLE)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        if self.layout is MocapLayout.FRAME:
            source = values["frame_topic"]
            self.create_subscription(MocapFrame, source, self._on_frame, MOCAP)
        else:
            source = self.pattern.format(body="<body>")
            for body in self.swarm.bodies:
                self.create_subscription(
                    PoseStamped,
                    self.pattern.format(body=body),
                    partial(self._on_pose, body),
                    MOCAP,
                )
        if not self.on_frame:
            self.create_timer(1.0 / values["publish_rate"], self._publish)
        self.create_timer(1.0 / values["diagnostics_rate"], self._publish_diagnostics)
        self._topic_regex = re.compile(
            "^" + re.escape(self.pattern).replace(re.escape("{body}"), "([^/]+)") + "$"
        )
        self.get_logger().info(f"bridging {self.swarm.size} bodies from {source}")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_pose(self, body: str, msg: PoseStamped) -> None:
        stamp, position, orientation = pose_of(msg)
        steps = int(self.estimator.clock_steps.sum())
        reason = self.rounds.add_pose(
            self.estimator,
            body,
            stamp,
            self._now(),
            position,
            orientation,
            msg.header.frame_id,
            self._publish if self.on_frame else _nothing,
        )
        if reason is not None:
            self._warn(body, reason)
            return
        if self.estimator.clock_steps.sum() != steps:
            self.get_logger().warning(f"the mocap clock stepped back: {body} re-acquired")

    def _on_frame(self, msg: MocapFrame) -> None:
        try:
            frame = frame_from_msg(msg)
        except ValueError as exc:
            self.malformed_frames += 1
            self.get_logger().warning(
                f"dropped a mocap frame: {exc} ({self.malformed_frames} so far)",
                throttle_duration_sec=WARN_EVERY,
            )
            return
        for body, reason in self.estimator.add_frame(frame, self._now(), msg.header.frame_id):
            self._warn(body, reason)
        if self.on_frame:
            self._publish()  # a frame message is complete by definition

    def _publish(self) -> None:
        if not self.estimator.seen_any:
            return
        self.state_pub.publish(fill_msg(SwarmState(), self.estimator.snapshot(self._now())))

    def _warn(self, body: str, reason: Rejection) -> None:
        now = self._now()
        key = (body, reason.value)
        if now - self._last_warned.get(key, -math.inf) < WARN_EVERY:
            return
        self._last_warned[key] = now
        stats = self.estimator.stats(body)
        count = stats.rejected[reason] if stats else self.estimator.unknown[body]
        self.get_logger().warning(f"dropped a pose of {body}: {reason.value} ({count} so far)")

    def _discover_unknown_bodies(self) -> list[str]:
        """Bodies publishing on the pattern that the swarm does not define."""
        known = set(self.swarm.bodies)
        found = []
        for topic, _types in self.get_topic_names_and_types():
            m = self._topic_regex.match(topic)
            if m and m.group(1) not in known:
                found.append(m.group(1))
                if self.estimator.unknown[m.group(1)] == 0:
                    self.estimator.unknown[m.group(1)] += 1
                    self._warn(m.group(1), Rejection.UNKNOWN_BODY)
        return sorted(found)

    def _publish_diagnostics(self) -> None:
        now = self._now()
        lo, hi = self.expected_rate
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        for body in self.swarm.bodies:
            stats = self.estimator.stats(body)
            assert stats is not None  # a body of the swarm
            rate = self.estimator.frame_rate(body, now)
            tracked = self.estimator.is_tracked(body, now)
            level, message = DiagnosticStatus.OK, "tracked"
            if not tracked:
                level, message = DiagnosticStatus.WARN, "untracked"
            elif not lo <= rate <= hi:
                level, message = (
                    DiagnosticStatus.WARN,
                    f"mocap rate {rate:.0f} Hz outside [{lo:g}, {hi:g}] Hz",
                )
            values = [
                ("rate_hz", f"{rate:.1f}"),
                ("accepted", str(stats.accepted)),
                ("staleness_s", f"{now - stats.last_receive:.3f}" if stats.accepted else "inf"),
                ("clock_steps", str(stats.clock_steps)),
            ]
            values += [
                (f"dropped_{r.value}", str(stats.rejected[r]))
                for r in Rejection
                if r is not Rejection.UNKNOWN_BODY
            ]
            arr.status.append(
                DiagnosticStatus(
                    level=level,
                    name=diagnostic_name(self, body),
                    message=message,
                    hardware_id=body,
                    values=[KeyValue(key=k, value=x) for k, x in values],
                )
            )
        unknown = (
            self._discover_unknown_bodies()
            if self.layout is MocapLayout.POSES
            else sorted(self.estimator.unknown)
        )
        arr.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.WARN if unknown else DiagnosticStatus.OK,
                name=diagnostic_name(self, "unknown bodies"),
                message=", ".join(unknown) if unknown else "none",
                values=[
                    KeyValue(key=b, value=str(n)) for b, n in sorted(self.estimator.unknown.items())
                ],
            )
        )
        arr.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.WARN if self.malformed_frames else DiagnosticStatus.OK,
                name=diagnostic_name(self, "input"),
                message=f"{self.layout.value}",
                values=[KeyValue(key="malformed_frames", value=str(self.malformed_frames))],
            )
        )
        self.diag_pub.publish(arr)

    def destroy_node(self) -> None:
        """Log what the bridge took of the mocap over its run, then destroy the node."""
        unknown = sum(self.estimator.unknown.values())
        dropped = int(self.estimator.rejected.sum()) + unknown
        self.get_logger().info(
            f"bridged {int(self.estimator.accepted.sum())} poses; dropped {dropped} poses and "
            f"{self.malformed_frames} malformed frames"
        )
        super().destroy_node()


def main() -> None:
    """Run the mocap_bridge node."""
    main_for(MocapBridge)
