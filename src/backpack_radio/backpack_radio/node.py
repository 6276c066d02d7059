"""backpack_radio node: /swarm/stimulus in, radio frames out; /radio/applied (what the base
station acknowledged), /radio/unacknowledged (sent, never acknowledged), /radio/status,
/diagnostics and the /radio/estop service.

    ros2 run backpack_radio backpack_radio --ros-args -p transport:=serial \
        -p serial.port:=/dev/ttyACM0

The driver runs on the steady (wall) clock whatever ``use_sim_time`` says: its watchdogs guard
a real device and must not stop when simulated time does. Published stamps use the node clock:
an applied stimulus is stamped when the driver read its ack (within one link tick).
"""

from __future__ import annotations

import time
from dataclasses import replace

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from std_srvs.srv import SetBool

from cyborg_common import pulse as pulse_msg
from cyborg_common.contract import LinkState
from cyborg_common.parameter import POSITIVE, ParamSpec, in_range, one_of, specs_of
from cyborg_common.ros.heartbeat import diagnostic_name
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import ParameterError, declare_parameters, declare_swarm
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.topics import (
    APPLIED,
    DIAGNOSTICS,
    ESTOP,
    RADIO_STATUS,
    REFUSED,
    STIMULUS,
    UNACKNOWLEDGED,
)
from cyborg_msgs.msg import BackpackStatus, RefusedStimulus, Stimulus, StimulusRound

from .driver import (
    DEFAULTS,
    LINK_UP_LOG,
    TRANSPORT_ERROR_LOG,
    DriverConfig,
    Sent,
    driver_from_values,
)
from .safety import Refusal, SafetyConfig
from .transports import DryRunTransport, SerialTransport, UdpTransport

TRANSPORTS = ("serial", "udp", "dry_run")
SPECS = (
    ParamSpec(
        "transport",
        "serial (a radio dongle), udp (a networked or simulated base station) or dry_run",
        one_of(*TRANSPORTS),
    ),
    ParamSpec("serial.port", "serial device of the base station"),
    ParamSpec("serial.baud", "baud rate", POSITIVE),
    ParamSpec("udp.remote_host", "address of the base station"),
    ParamSpec("udp.remote_port", "UDP port of the base station", in_range(1, 65535)),
    ParamSpec(
        "udp.local_host",
        "address to bind; loopback unless a real networked base station needs more",
    ),
    ParamSpec("udp.local_port", "UDP port to bind (0: any free port)", in_range(0, 65535)),
    ParamSpec("tick_rate", "Hz of link upkeep (acks, heartbeat, watchdogs, reconnects)", POSITIVE),
    ParamSpec("status_rate", "Hz of /radio/status and /diagnostics", POSITIVE),
    *specs_of(SafetyConfig),
    *specs_of(DriverConfig),
    ParamSpec(
        "link.telemetry_timeout", "s without telemetry from a backpack: its link is down", POSITIVE
    ),
)


class BackpackRadio(Node):
    """The radio as a node: /swarm/stimulus in, frames out, status, diagnostics and the e-stop."""

    def __init__(self) -> None:
        super().__init__("backpack_radio")
        swarm = declare_swarm(self)
        values = declare_parameters(self, SPECS, DEFAULTS.load())
        self.transport = self._transport(values)
        try:
            self.driver = driver_from_values(values, list(swarm.ids), self.transport)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        self.safety = safety = self.driver.safety
        self.malformed = 0
        self._reported_link_up = False  # the link's state and transport error as last logged
        self._reported_error: str | None = None

        self.applied_pub = self.create_publisher(Stimulus, APPLIED, RELIABLE)
        self.unacked_pub = self.create_publisher(Stimulus, UNACKNOWLEDGED, RELIABLE)
        self.refused_pub = self.create_publisher(RefusedStimulus, REFUSED, RELIABLE)
        self.status_pub = self.create_publisher(BackpackStatus, RADIO_STATUS, RELIABLE)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        self.create_subscription(StimulusRound, STIMULUS, self._on_round, RELIABLE)
        self.create_service(SetBool, ESTOP, self._on_estop)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0 / values["tick_rate"], self._tick, clock=self._steady)
        self.create_timer(1.0 / values["status_rate"], self._publish_status, clock=self._steady)
        self.get_logger().info(
            f"radio over {values['transport']}, max {safety.config.max_amplitude:g} V, "
            f"duty limit {safety.config.duty_limit:g}"
        )

    @staticmethod
    def _transport(values: dict):
        if values["transport"] == "serial":
            return SerialTransport(values["serial.port"], values["serial.baud"])
        if values["transport"] == "udp":
            return UdpTransport(
                (values["udp.remote_host"], values["udp.remote_port"]),
                (values["udp.local_host"], values["udp.local_port"]),
            )
        return DryRunTransport()

    def _on_round(self, msg: StimulusRound) -> None:
        """A tracker's round: its valid pulses sent at once, in one frame."""
        try:
            pulses, refused = pulse_msg.round_from_msg(msg)
        except ValueError as exc:
            pulses, refused = [], [str(exc)]
        if refused:
            self.malformed += len(refused)
            self.get_logger().warning(
                f"refused stimuli: {'; '.join(refused)} ({self.malformed} so far)",
                throttle_duration_sec=5.0,
            )
        now = time.monotonic()
        for pulse in pulses:
            self.driver.submit(pulse, now)
        self.driver.send_pending(now)  # it reads the link too: an ack may bring it up here
        self._report_link()
        self._publish_outcomes()

    def _tick(self) -> None:
        self.driver.tick(time.monotonic())
        self._report_link()
        self._publish_outcomes()

    def _report_link(self) -> None:
        """Log the link's changes and new transport errors since the last report, whichever call
        of the driver brought them (launchers wait for LINK_UP_LOG)."""
        link_up, error = self.driver.link_up, self.driver.last_error
        # (rclpy fixes a log call's severity at its first use: one call per severity)
        if link_up != self._reported_link_up and link_up:
            self.get_logger().info(LINK_UP_LOG)
        elif link_up != self._reported_link_up:
            self.get_logger().warning("radio link down")
        if error not in (None, self._reported_error):
            self.get_logger().error(f"{TRANSPORT_ERROR_LOG} {error}")
        self._reported_link_up, self._reported_error = link_up, error

    def _publish_outcomes(self) -> None:
        """Applied (acknowledged), unacknowledged and refused pulses, each once."""
        stamp = self.get_clock().now().to_msg()
        for pub, outcomes in (
            (self.applied_pub, self.driver.take_applied()),
            (self.unacked_pub, self.driver.take_unacknowledged()),
        ):
            for sent in outcomes:
                pub.publish(self._outcome(sent, stamp))
        for pulse, reason in self.driver.take_refused():
            refused = RefusedStimulus(reason=reason.value)
            refused.header.stamp = stamp
            pulse_msg.fill_msg(refused.stimulus, pulse)
            self.refused_pub.publish(refused)

    @staticmethod
    def _outcome(sent: Sent, stamp) -> Stimulus:
        msg = pulse_msg.fill_msg(Stimulus(), replace(sent.pulse, amplitude=sent.admitted.amplitude))
        msg.header.stamp = stamp
        return msg

    def _on_estop(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self.driver.set_estop(request.data, time.monotonic())
        self._publish_outcomes()  # what was queued, refused by it
        response.success = True
        response.message = (
            "e-stop set: every command refused, stop-all sent" if request.data else "e-stop cleared"
        )
        if request.data:
            self.get_logger().warning(response.message)
        else:
            self.get_logger().info(response.message)
        return response

    def _publish_status(self) -> None:
        now = time.monotonic()
        stamp = self.get_clock().now().to_msg()
        diag = DiagnosticArray()
        diag.header.stamp = stamp
        for cid, link in self.driver.backpacks.items():
            counters = self.safety.counters[cid]
            state = self.driver.link_state(cid, now)
            msg = BackpackStatus(
                cyborg_id=cid,
                link_state=int(state),
                battery=link.battery_mv / 1000 if link.battery_mv is not None else 0.0,
                link_quality=link.link_quality,
                frames_sent=link.frames_sent,
                frames_acked=link.frames_acked,
                frames_dropped=link.frames_dropped,
                commands_clamped=counters.clamped,
                commands_refused=sum(counters.refused.values()),
                commands_unacknowledged=link.unacknowledged,
                stimulated_time=counters.stimulated_time,
                estop=self.driver.estop,
            )
            msg.header.stamp = stamp
            self.status_pub.publish(msg)
            level = DiagnosticStatus.OK if state is LinkState.UP else DiagnosticStatus.WARN
            values = {
                "link": state.name,
                "battery_v": f"{msg.battery:.2f}",
                "frames_sent": link.frames_sent,
                "frames_acked": link.frames_acked,
                "frames_dropped": link.frames_dropped,
                "unacknowledged": link.unacknowledged,
                "clamped": counters.clamped,
                "stimulated_time_s": f"{counters.stimulated_time:.2f}",
                **{f"refused_{r.value}": counters.refused[r] for r in Refusal},
            }
            diag.status.append(
                DiagnosticStatus(
                    level=level,
                    name=diagnostic_name(self, f"backpack {cid}"),
                    message=state.name.lower(),
                    hardware_id=str(cid),
                    values=[KeyValue(key=k, value=str(x)) for k, x in values.items()],
                )
            )
        radio = {
            "open": self.driver.open,
            "link_up": self.driver.link_up,
            "estop": self.driver.estop,
            "link_losses": self.driver.link_losses,
            "refused_unknown_backpack": self.safety.unknown_refused,
            "malformed_requests": self.malformed,
            "transport_error": self.driver.last_error or "none",
            **{f"stop_all_{r.value}": n for r, n in self.driver.stops_sent.items()},
            **{f"rx_{k}": n for k, n in self.driver.decoder.errors.items()},
        }
        if isinstance(self.transport, UdpTransport):
            radio["rx_foreign_dropped"] = self.transport.foreign_dropped
        level = (
            DiagnosticStatus.ERROR
            if self.driver.estop or not self.driver.link_up
            else DiagnosticStatus.OK
        )
        diag.status.append(
            DiagnosticStatus(
                level=level,
                name=diagnostic_name(self, "link"),
                message="e-stop"
                if self.driver.estop
                else ("up" if self.driver.link_up else "down"),
                values=[KeyValue(key=k, value=str(x)) for k, x in radio.items()],
            )
        )
        self.diag_pub.publish(diag)

    def destroy_node(self) -> None:
        """Stop every backpack and close the transport, then the node."""
        self.driver.shutdown(time.monotonic())
        super().destroy_node()


def main() -> None:
    """Run the backpack_radio node."""
    main_for(BackpackRadio)
