"""The operator's commands, with or without ros2cli (``scripts/ros2_run.sh cyborg_common ...``).

    estop on|off [--timeout S]            set or clear the radio's e-stop (/radio/estop)
    goal X Y [--frame F] [--hold]         send the leader a goal (m) on /swarm/goal

Both take ``--ros-args -r __ns:=/exp1`` for an experiment run in a namespace.

``estop`` prints the radio's answer and exits 0 once it answered, 1 when no radio answered in
time. ``goal`` publishes latched (transient local: a planner that starts later still gets it while
the command runs), waits until every subscriber of /swarm/goal has acknowledged it, then exits;
``--hold`` keeps it latched until Ctrl-C. ``topic_check --all`` lists the live topics.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

import rclpy
from geometry_msgs.msg import PointStamped
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_srvs.srv import SetBool

from .arena_frame import goal_refusal
from .cli import EXIT_FAILED, EXIT_OK, EXIT_USAGE
from .ros.node_parameters import ParameterError, declare_arena_frame
from .ros.qos import LATCHED
from .topics import ESTOP, GOAL

__all__ = ["estop_main", "goal_main"]


def _args(argv: list[str] | None) -> list[str]:
    return rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)[1:]


def estop_main(argv: list[str] | None = None) -> None:
    """Set or clear the e-stop and print the radio's answer."""
    ap = argparse.ArgumentParser(prog="estop", description="set or clear the radio's e-stop")
    ap.add_argument("state", choices=("on", "off"))
    ap.add_argument("--timeout", type=float, default=10.0, help="s to wait for the radio")
    args = ap.parse_args(_args(argv))
    sys.exit(_run("operator_estop", argv, lambda node: _estop(node, args)))


def _run(name: str, argv: list[str] | None, body: Callable[[Node], int]) -> int:
    """``body`` on a node of its own, until it returns or Ctrl-C (EXIT_FAILED then); its code."""
    rclpy.init(args=argv)
    node = Node(name)
    try:
        return body(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        return EXIT_FAILED
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _estop(node: Node, args: argparse.Namespace) -> int:
    client = node.create_client(SetBool, ESTOP)
    if not client.wait_for_service(timeout_sec=args.timeout):
        print(f"estop: no {client.srv_name} within {args.timeout:g} s: is backpack_radio up?")
        return EXIT_FAILED
    future = client.call_async(SetBool.Request(data=args.state == "on"))
    rclpy.spin_until_future_complete(node, future, timeout_sec=args.timeout)
    if not (future.done() and future.result().success):
        print(f"estop: the radio did not confirm within {args.timeout:g} s")
        return EXIT_FAILED
    print(f"estop: {future.result().message}")
    return EXIT_OK


def goal_main(argv: list[str] | None = None) -> None:
    """Publish a goal, latched, until every subscriber acknowledged it (or, with --hold, until
    Ctrl-C)."""
    ap = argparse.ArgumentParser(prog="goal", description="send the leader a goal (m)")
    ap.add_argument("x", type=float)
    ap.add_argument("y", type=float)
    ap.add_argument("--frame", default="world", help="frame of the goal (default world)")
    ap.add_argument("--hold", action="store_true", help="keep it latched until Ctrl-C")
    ap.add_argument("--timeout", type=float, default=10.0, help="s to wait for subscribers")
    args = ap.parse_args(_args(argv))
    sys.exit(_run("operator_goal", argv, lambda node: _goal(node, args)))


def _goal(node: Node, args: argparse.Namespace) -> int:
    try:
        refusal = goal_refusal(declare_arena_frame(node), args.x, args.y)
    except ParameterError as exc:
        refusal = str(exc)
    if refusal is not None:
        print(f"goal: refused: {refusal} (arena_frame.bounds)", file=sys.stderr)
        return EXIT_USAGE
    pub = node.create_publisher(PointStamped, GOAL, LATCHED)
    msg = PointStamped()
    msg.header.frame_id = args.frame
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.point.x, msg.point.y = args.x, args.y
    deadline = time.monotonic() + args.timeout
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    pub.publish(msg)
    readers = pub.get_subscription_count()
    acked = readers > 0 and pub.wait_for_all_acked(
        rclpy.duration.Duration(seconds=max(0.0, deadline - time.monotonic()))
    )
    print(
        f"goal: ({args.x:g}, {args.y:g}) m in {args.frame} "
        + (f"acknowledged by {readers} subscriber(s)" if acked else "not acknowledged")
    )
    if args.hold:
        print("goal: held (latched) until Ctrl-C")
        try:
            rclpy.spin(node)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
    return EXIT_OK if acked else EXIT_FAILED
