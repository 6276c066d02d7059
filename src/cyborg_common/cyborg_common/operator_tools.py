"""The operator's commands, with or without ros2cli (``scripts/ros2_run.sh cyborg_common ...``).

    estop on|off [--timeout S]            set or clear the radio's e-stop (/radio/estop)
    goal X Y [--frame F] [--hold]         send the leader a goal (m) on /swarm/goal

Both take ``--ros-args -r __ns:=/exp1`` for an experiment run in a namespace.

``estop`` prints the radio's answer and exits 0 once it answered, 1 when no radio answered in
time. ``goal`` publishes latched (transient local: a planner that starts later still gets it while
the command runs) and waits until the leader confirms it on /swarm/goal_in_force and, when the
graph's recorder runs, until the recorder has subscribed (so the goal is in the bag) and every
subscriber acknowledged it; it exits 0 once the leader took it, 1 if it did not in time.
``--hold`` keeps it latched until Ctrl-C. ``topic_check --all`` lists the live topics.
"""

from __future__ import annotations

import argparse
import contextlib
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
from .ros.qos import GOAL_HISTORY, LATCHED
from .topics import ESTOP, GOAL, GOAL_IN_FORCE, RECORDER_NODE

__all__ = ["estop_main", "goal_main"]

HISTORY_SETTLE_S = 0.3  # s the leader's newest goal in force must stay the newest
# s the latched goal stays up at least, for a recorder discovered late (under load, a recorder was
# discovered more than a second after the command started)
RECORDER_LINGER_S = 3.0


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
    ap.add_argument(
        "--frame", help="frame of the goal (default: the arena frame, arena_frame.name)"
    )
    ap.add_argument("--hold", action="store_true", help="keep it latched until Ctrl-C")
    ap.add_argument(
        "--timeout", type=float, default=10.0, help="s to wait for the leader to take it"
    )
    args = ap.parse_args(_args(argv))
    sys.exit(_run("operator_goal", argv, lambda node: _goal(node, args)))


def _goal(node: Node, args: argparse.Namespace) -> int:
    try:
        arena = declare_arena_frame(node)
    except ParameterError as exc:
        print(f"goal: refused: {exc}", file=sys.stderr)
        return EXIT_USAGE
    frame = args.frame or arena.name
    refusal = goal_refusal(arena, args.x, args.y, frame)
    if refusal is not None:
        print(f"goal: refused: {refusal} (arena_frame.*)", file=sys.stderr)
        return EXIT_USAGE
    pub = node.create_publisher(PointStamped, GOAL, LATCHED)
    in_force: list[tuple[float, float, float]] = []  # monotonic s received, x m, y m

    def confirmed(m: PointStamped) -> None:
        in_force.append((time.monotonic(), m.point.x, m.point.y))

    node.create_subscription(PointStamped, GOAL_IN_FORCE, confirmed, GOAL_HISTORY)
    msg = PointStamped()
    msg.header.frame_id = frame
    msg.header.stamp = node.get_clock().now().to_msg()
    msg.point.x, msg.point.y = args.x, args.y
    deadline = time.monotonic() + args.timeout
    pub.publish(msg)  # latched: a subscription that matches while the command runs gets it too

    def taken() -> bool:
        """The leader's newest goal in force is this one, and no newer came for a while (its
        history arrives at once on matching: an old equal goal is soon followed by the rest)."""
        if not in_force:
            return False
        received, x, y = in_force[-1]
        return (x, y) == (args.x, args.y) and time.monotonic() - received >= HISTORY_SETTLE_S

    def recorder_matched() -> bool:
        """Every subscription this command knows of is matched, the recorder's among them when
        it runs (it subscribes to the goal's topic as soon as it sees it)."""
        infos = node.get_subscriptions_info_by_topic(pub.topic_name)
        recording = (RECORDER_NODE, node.get_namespace()) in node.get_node_names_and_namespaces()
        seen = any(info.node_name == RECORDER_NODE for info in infos)
        return pub.get_subscription_count() >= len(infos) and (seen or not recording)

    # a recorder this command has not yet discovered: it takes the latched goal if it matches
    # within the first second
    linger_until = time.monotonic() + RECORDER_LINGER_S
    while time.monotonic() < deadline and not (
        taken() and recorder_matched() and time.monotonic() >= linger_until
    ):
        rclpy.spin_once(node, timeout_sec=0.05)
    readers = pub.get_subscription_count()
    acked = readers > 0 and pub.wait_for_all_acked(
        rclpy.duration.Duration(seconds=max(0.0, deadline - time.monotonic()))
    )
    done = taken()
    print(
        f"goal: ({args.x:g}, {args.y:g}) m in {frame} "
        + (f"acknowledged by {readers} subscriber(s)" if acked else "not acknowledged")
        + (
            ", in force at the leader"
            if done
            else f"; the leader did not confirm it on {GOAL_IN_FORCE} within {args.timeout:g} s "
            "(is leader_planner up? its log says why it refuses a goal)"
        )
    )
    if args.hold:
        print("goal: held (latched) until Ctrl-C")
        with contextlib.suppress(KeyboardInterrupt, ExternalShutdownException):
            rclpy.spin(node)
    return EXIT_OK if done else EXIT_FAILED
