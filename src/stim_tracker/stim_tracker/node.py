"""stim_tracker node: /swarm/state and /swarm/plans in, /swarm/stimulus and /diagnostics out.

One tracker for the whole swarm (leader and followers). It decides each planning round as it
arrives, on the newest swarm state, so a round is acted on at once (no tick to wait for), and
sends the round's pulses in one message, stamped with the state they were decided on. Stale or
untracked cyborgs get nothing. Times are the node clock (simulated time with ``use_sim_time``).
"""

from __future__ import annotations

import math
from functools import partial

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from cyborg_common import plan_round
from cyborg_common import pulse as pulse_msg
from cyborg_common.contract import StimulusKind
from cyborg_common.parameter import POSITIVE, ParamSpec, from_values, specs_of
from cyborg_common.ros.heartbeat import diagnostic_name
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import (
    LiveParameters,
    ParameterError,
    declare_parameters,
    declare_swarm,
)
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm_state import SwarmArrays, from_msg
from cyborg_common.topics import DIAGNOSTICS, PLANS, STATE, STIMULUS
from cyborg_msgs.msg import PlanRound, StimulusRound, SwarmState

from .tracker import DEFAULTS, TrackerParams, plan_inputs, tracker_from_values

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
        # the thresholds and amplitudes, settable with `ros2 param set` from the next round on
        LiveParameters(
            self, SPECS, values, partial(from_values, TrackerParams), self.tracker.retune
        )
        self._state: SwarmArrays | None = None
        self._state_received = -math.inf
        self.bad_states = 0
        self.bad_plans = 0
        self.bad_rounds = 0
        self._silent: set[int] = set()  # cyborgs whose planner went silent, as last reported
        self.stim_pub = self.create_publisher(StimulusRound, STIMULUS, RELIABLE)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        self.create_subscription(SwarmState, STATE, self._on_state, RELIABLE)
        self.create_subscription(PlanRound, PLANS, self._on_round, RELIABLE)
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

    def _on_round(self, msg: PlanRound) -> None:
        now = self._now()
        try:
            plans = plan_inputs(plan_round.from_msg(msg), now)
        except ValueError as exc:
            self.bad_rounds += 1
            self.get_logger().warning(
                f"dropped a malformed planning round ({self.bad_rounds} so far): {exc}",
                throttle_duration_sec=5.0,
            )
            return
        state = self._state
        pulses, dropped = self.tracker.decide_round(plans, state, self._state_received, now)
        if dropped:
            self.bad_plans += len(dropped)
            self.get_logger().warning(
                f"dropped the plans of cyborgs {' '.join(map(str, dropped))} with a non-finite "
                f"orientation or target ({self.bad_plans} so far)",
                throttle_duration_sec=5.0,
            )
        if pulses and state is not None:  # a pulse is only ever decided on a state
            self.stim_pub.publish(
                pulse_msg.fill_round(StimulusRound(), pulses, state.stamp, state.frame_id)
            )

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
                    KeyValue(key="dropped_rounds", value=str(self.bad_rounds)),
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


def main() -> None:
    """Run the stim_tracker node."""
    main_for(StimTracker)
