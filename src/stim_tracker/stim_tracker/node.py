"""stim_tracker node: /swarm/state and /swarm/plans in, /swarm/stimulus and /diagnostics out.

One tracker for the whole swarm (leader and followers). It decides as each plan arrives, on the
newest swarm state, so a plan is acted on at once (no tick to wait for); each stimulus is
stamped with the state it was decided on. Stale or untracked cyborgs get nothing. Times are
the node clock (simulated time with ``use_sim_time``).
"""

from __future__ import annotations

import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from cyborg_common import pulse as pulse_msg
from cyborg_common.contract import StimulusKind
from cyborg_common.heartbeat import diagnostic_name
from cyborg_common.node_main import main_for
from cyborg_common.node_parameters import ParameterError, declare_parameters, declare_swarm
from cyborg_common.parameter import POSITIVE, ParamSpec, specs_of
from cyborg_common.qos import RELIABLE
from cyborg_common.stamps import to_parts
from cyborg_common.swarm_state import SwarmArrays, from_msg
from cyborg_common.topics import DIAGNOSTICS, PLANS, STATE, STIMULUS
from cyborg_msgs.msg import MotionPlan, Stimulus, SwarmState

from .tracker import DEFAULTS, PlanInput, TrackerParams, tracker_from_values

PLANNER_SILENT = "planner silent"
SPECS = (
    ParamSpec("diagnostics_rate", "Hz of /diagnostics", POSITIVE),
    *specs_of(TrackerParams),
)


class StimTracker(Node):
    """The tracker as a node: states and plans in, stimuli and diagnostics out."""

    def __init__(self) -> None:
        super().__init__("stim_tracker")
        swarm = declare_swarm(self)
        values = declare_parameters(self, SPECS, DEFAULTS.load())
        try:
            self.tracker = tracker_from_values(values, list(swarm.ids))
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        self._state: SwarmArrays | None = None
        self._state_received = -math.inf
        self.bad_states = 0
        self.bad_plans = 0
        self._silent: set[int] = set()  # cyborgs whose planner went silent, as last reported
        self.stim_pub = self.create_publisher(Stimulus, STIMULUS, RELIABLE)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        self.create_subscription(SwarmState, STATE, self._on_state, RELIABLE)
        self.create_subscription(MotionPlan, PLANS, self._on_plan, RELIABLE)
        self.create_timer(1.0 / values["diagnostics_rate"], self._publish_diagnostics)
        self.get_logger().info(f"tracking {swarm.size} cyborgs")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_state(self, msg: SwarmState) -> None:
        try:
            self._state = from_msg(msg)
        except ValueError as exc:
            self.bad_states += 1
            self.get_logger().warning(
                f"dropped a malformed swarm state ({self.bad_states} so far): {exc}",
                throttle_duration_sec=5.0,
            )
            return
        self._state_received = self._now()

    def _on_plan(self, msg: MotionPlan) -> None:
        now = self._now()
        if not self.tracker.update_plan(plan_input(msg, now)):
            self.bad_plans += 1
            self.get_logger().warning(
                f"dropped a plan of cyborg {msg.cyborg_id} with a non-finite orientation or "
                f"target ({self.bad_plans} so far)",
                throttle_duration_sec=5.0,
            )
            return
        state = self._state
        pulse = self.tracker.decide(msg.cyborg_id, state, self._state_received, now)
        if pulse is not None and state is not None:  # a pulse is only ever decided on a state
            out = pulse_msg.fill_msg(Stimulus(), pulse)
            out.header.stamp.sec, out.header.stamp.nanosec = to_parts(state.stamp)
            out.header.frame_id = state.frame_id
            self.stim_pub.publish(out)

    def _publish_diagnostics(self) -> None:
        now = self._now()
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        silent = {cid for cid in self.tracker.counters if self.tracker.planner_silent(cid, now)}
        self._report_silence(silent)
        for cid, c in self.tracker.counters.items():
            values = {
                "pulses_left": c.pulses[StimulusKind.LEFT],
                "pulses_right": c.pulses[StimulusKind.RIGHT],
                "pulses_accelerate": c.pulses[StimulusKind.ACCELERATE],
                "stimulated_time_s": f"{c.stimulated_time:.2f}",
                "last_stimulus_s": f"{c.last_stimulus:.2f}"
                if c.last_stimulus > -math.inf
                else "never",
                "autonomy": f"{self.tracker.autonomy(cid, now):.3f}",
            }
            arr.status.append(
                DiagnosticStatus(
                    level=DiagnosticStatus.WARN if cid in silent else DiagnosticStatus.OK,
                    name=diagnostic_name(self, f"cyborg {cid}"),
                    hardware_id=str(cid),
                    message=PLANNER_SILENT if cid in silent else "planned",
                    values=[KeyValue(key=k, value=str(x)) for k, x in values.items()],
                )
            )
        arr.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.WARN if silent else DiagnosticStatus.OK,
                name=diagnostic_name(self, "planners"),
                message=f"{len(silent)} of {len(self.tracker.counters)} without a fresh plan",
                values=[
                    KeyValue(key="silent", value=" ".join(map(str, sorted(silent)))),
                    KeyValue(key="dropped_plans", value=str(self.bad_plans)),
                    KeyValue(key="dropped_states", value=str(self.bad_states)),
                ],
            )
        )
        self.diag_pub.publish(arr)

    def _report_silence(self, silent: set[int]) -> None:
        """Log when planners fall silent (no plan for plan_timeout) and when they resume."""
        if silent - self._silent and self.tracker.started is not None:
            ids = " ".join(map(str, sorted(silent - self._silent)))
            self.get_logger().warning(f"{PLANNER_SILENT}: no fresh plan for cyborgs {ids}")
        if self._silent - silent:
            ids = " ".join(map(str, sorted(self._silent - silent)))
            self.get_logger().info(f"plans resumed for cyborgs {ids}")
        self._silent = silent


def plan_input(msg: MotionPlan, received: float) -> PlanInput:
    """What the tracker takes of a MotionPlan received at ``received`` (s)."""
    return PlanInput(
        msg.cyborg_id,
        msg.mode,
        msg.desired_orientation,
        (msg.target_position.x, msg.target_position.y),
        received,
    )


def main() -> None:
    """Run the stim_tracker node."""
    main_for(StimTracker)
