"""Every node's heartbeat on /diagnostics: one status a second, on the steady clock, so a node
that is alive says so even while simulated time stands still, and one that hangs or dies falls
silent. :func:`cyborg_common.ros.node_main.run_nodes` starts it for every node it runs.
"""

from __future__ import annotations

import os
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from ..topics import DIAGNOSTICS
from .qos import RELIABLE

__all__ = ["HEARTBEAT", "HEARTBEAT_PERIOD", "diagnostic_name", "start_heartbeat", "status_name"]

HEARTBEAT_PERIOD = 1.0  # s between a node's heartbeats (steady clock)
HEARTBEAT = "heartbeat"  # what a heartbeat status is about


def status_name(node_name: str, what: str) -> str:
    """The name of a status on /diagnostics of the node ``node_name`` (fully qualified: after
    its namespace, if it has one, since every experiment in a domain shares /diagnostics, as
    diagnostic tools expect), then what the status is about."""
    return f"{node_name.lstrip('/')}: {what}"


def diagnostic_name(node: Node, what: str) -> str:
    """The name of one of ``node``'s statuses on /diagnostics (:func:`status_name`)."""
    return status_name(node.get_fully_qualified_name(), what)


def start_heartbeat(node: Node) -> None:
    """Publish ``node``'s heartbeat on /diagnostics every :data:`HEARTBEAT_PERIOD` s: its uptime,
    process id and beat count."""
    publisher = node.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
    started = time.monotonic()
    beats = 0

    def beat() -> None:
        nonlocal beats
        beats += 1
        arr = DiagnosticArray()
        arr.header.stamp = node.get_clock().now().to_msg()
        uptime = time.monotonic() - started
        values = {"uptime_s": f"{uptime:.1f}", "pid": os.getpid(), "beat": beats}
        arr.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=diagnostic_name(node, HEARTBEAT),
                message="alive",
                hardware_id=node.get_fully_qualified_name(),
                values=[KeyValue(key=k, value=str(v)) for k, v in values.items()],
            )
        )
        publisher.publish(arr)

    node.create_timer(HEARTBEAT_PERIOD, beat, clock=Clock(clock_type=ClockType.STEADY_TIME))
