"""onboard_localiser node: every cyborg's onboard estimate, as the swarm state.

Subscribes each backpack's ``imu/<body>`` (sensor_msgs/Imu), ``imu/step_speeds`` and
``uwb/ranges``; publishes ``onboard/state`` (cyborg_msgs/SwarmState, the layout mocap_bridge
publishes on /swarm/state) at ``publish_rate`` and its counters and each cyborg's position
uncertainty on /diagnostics. One process hosts every cyborg's filter, as swarm_planners hosts
every follower's planner; on hardware each backpack would run its own. With ``sim_run.sh
--sensing onboard`` the planners and the tracker take onboard/state instead of /swarm/state.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from sensor_msgs.msg import Imu

from cyborg_common.parameter import POSITIVE, ParamSpec, specs_of
from cyborg_common.ros.heartbeat import diagnostic_name
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import (
    ParameterError,
    declare_arena_frame,
    declare_parameters,
    declare_swarm,
)
from cyborg_common.ros.qos import MOCAP, RELIABLE
from cyborg_common.sensing import imu_from_msg, ranges_from_msg, speeds_from_msg
from cyborg_common.swarm_state import fill_msg
from cyborg_common.topics import DIAGNOSTICS, IMU, ONBOARD_STATE, STEP_SPEEDS, UWB_RANGES
from cyborg_msgs.msg import StepSpeeds, SwarmState, UwbRanges

from .localiser import DEFAULTS, LocaliserParams, localiser_from_values

SPECS = (
    ParamSpec("publish_rate", "Hz of onboard/state", POSITIVE),
    *specs_of(LocaliserParams),
)
DIAGNOSTICS_PERIOD = 1.0  # s (simulated or wall, as the node's clock)


class OnboardLocaliserNode(Node):
    """The localisers as a node: IMU, speeds and ranges in; onboard/state and /diagnostics out."""

    def __init__(self) -> None:
        super().__init__("onboard_localiser")
        self.swarm = declare_swarm(self)
        # the anchors and the estimates are in the arena frame
        self.frame_id = declare_arena_frame(self).name
        values = declare_parameters(self, SPECS, DEFAULTS.load())
        try:
            self.localiser = localiser_from_values(values, self.swarm)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        self.malformed = 0
        self.state_pub = self.create_publisher(SwarmState, ONBOARD_STATE, RELIABLE)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        for i, body in enumerate(self.swarm.bodies):
            self.create_subscription(Imu, IMU.format(body=body), partial(self._on_imu, i), MOCAP)
        self.create_subscription(StepSpeeds, STEP_SPEEDS, self._on_speeds, MOCAP)
        self.create_subscription(UwbRanges, UWB_RANGES, self._on_ranges, MOCAP)
        self.create_timer(1.0 / values["publish_rate"], self._publish)
        self.create_timer(DIAGNOSTICS_PERIOD, self._publish_diagnostics)
        anchors = len(self.swarm.anchors)
        self.get_logger().info(
            f"localising {self.swarm.size} cyborgs onboard (IMU + UWB, {anchors} anchors)"
        )

    def _dropped(self, what: str, exc: ValueError) -> None:
        self.malformed += 1
        self.get_logger().warning(
            f"dropped {what}: {exc} ({self.malformed} so far)", throttle_duration_sec=5.0
        )

    def _on_imu(self, i: int, msg: Imu) -> None:
        try:
            self.localiser.add_imu(i, imu_from_msg(msg))
        except ValueError as exc:
            self._dropped("an IMU message", exc)

    def _on_speeds(self, msg: StepSpeeds) -> None:
        try:
            _, ids, speed, variance = speeds_from_msg(msg)
        except ValueError as exc:
            self._dropped("a speeds message", exc)
            return
        self.localiser.add_speeds(ids, speed, variance)

    def _on_ranges(self, msg: UwbRanges) -> None:
        try:
            self.localiser.add_ranges(ranges_from_msg(msg))
        except ValueError as exc:
            self._dropped("a ranging round", exc)
            return

    def _publish(self) -> None:
        now = self.get_clock().now()
        msg = fill_msg(SwarmState(), self.localiser.state(now.nanoseconds * 1e-9))
        msg.header.frame_id = self.frame_id
        self.state_pub.publish(msg)

    def _publish_diagnostics(self) -> None:
        loc = self.localiser
        sigma, tracked = loc.position_sigma(), loc.tracked()
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        counters = {k: str(v) for k, v in vars(loc.counters).items()}
        counters["malformed_messages"] = str(self.malformed)
        arr.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.OK if tracked.all() else DiagnosticStatus.WARN,
                name=diagnostic_name(self, "swarm"),
                message=f"{int(tracked.sum())}/{len(tracked)} tracked",
                values=[KeyValue(key=k, value=v) for k, v in counters.items()]
                + [
                    KeyValue(key=f"sigma_m_{b}", value="inf" if np.isinf(s) else f"{s:.3f}")
                    for b, s in zip(self.swarm.bodies, sigma, strict=True)
                ],
            )
        )
        self.diag_pub.publish(arr)


def main() -> None:
    """Run the onboard_localiser node."""
    main_for(OnboardLocaliserNode)
