"""topic_check: is a feed live? Waits for topics and measures their rates.

    topic_check [--timeout S] [--window S] [--min-rate HZ] TOPIC [TOPIC ...]
    topic_check --all [--window S]        every live topic with its type and rate

Exits 0 when every topic has a publisher and arrives at least at ``--min-rate`` over a
measuring window, 1 otherwise, printing one line per topic. ros2cli's ``ros2 topic hz`` is not
on every machine; ``scripts/real_run.sh`` uses this to refuse to start on a dead mocap feed.
Messages are taken raw (no deserialisation), with best-effort QoS, which matches both reliable
and best-effort publishers.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node, NodeNameNonExistentError
from rclpy.qos import qos_profile_sensor_data

from .interfaces import message_class


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line's options."""
    ap = argparse.ArgumentParser(prog="topic_check", description=__doc__.split("\n\n")[0])
    ap.add_argument("topics", nargs="*")
    ap.add_argument(
        "--all", action="store_true", help="list every topic with a publisher, type and rate"
    )
    ap.add_argument(
        "--timeout", type=float, default=10.0, help="s to wait for publishers (default 10)"
    )
    ap.add_argument(
        "--window", type=float, default=2.0, help="s over which rates are measured (default 2)"
    )
    ap.add_argument(
        "--min-rate",
        type=float,
        default=0.0,
        help="Hz each topic must reach (default: any message)",
    )
    args = ap.parse_args(argv)
    if not args.all and not args.topics:
        ap.error("name topics or give --all")
    return args


# s without news after which --all takes discovery as complete: Fast DDS's participant
# announcement period (3 s), so a participant whose first announcements were lost or late (a
# loaded machine: one second saw only the probe's node) is heard from once more meanwhile
DISCOVERY_SETTLE = 3.0


def live_topics(node: Node, timeout: float) -> dict[str, str]:
    """Every topic with a publisher and its type (but /rosout and /parameter_events, which every
    node has), once discovery settled (at most ``timeout`` s).

    Discovery has settled when nothing new was learnt for :data:`DISCOVERY_SETTLE` s and every
    node seen has its publishers known: DDS tells a node's name before its endpoints, and on a
    loaded machine the endpoints can come seconds later (a quiet second alone missed them).
    """

    def seen() -> tuple[dict[str, str], bool]:
        topics = {
            topic: types[0]
            for topic, types in sorted(node.get_topic_names_and_types())
            if topic not in ("/rosout", "/parameter_events") and node.count_publishers(topic) > 0
        }
        try:
            complete = all(
                node.get_publisher_names_and_types_by_node(name, namespace)
                for name, namespace in node.get_node_names_and_namespaces()
            )
        except NodeNameNonExistentError:  # a node left while being looked at: look again
            complete = False
        return topics, complete

    start = last_change = time.monotonic()
    topics, complete = seen()
    while time.monotonic() - start < timeout and (
        not complete or time.monotonic() - last_change < DISCOVERY_SETTLE
    ):
        rclpy.spin_once(node, timeout_sec=0.05)
        now, complete = seen()
        if now != topics or not complete:
            topics, last_change = now, time.monotonic()
    return topics


def check(node: Node, topics: list[str], timeout: float, window: float) -> dict[str, float]:
    """Return the measured rate (Hz) of each topic; 0.0 for one that never appeared."""
    deadline = time.monotonic() + timeout
    types: dict[str, str] = {}
    while len(types) < len(topics) and time.monotonic() < deadline:
        known = dict(node.get_topic_names_and_types())
        types = {t: known[t][0] for t in topics if t in known and node.count_publishers(t) > 0}
        rclpy.spin_once(node, timeout_sec=0.05)
    arrivals: dict[str, list[float]] = {t: [] for t in types}
    for topic, type_name in types.items():

        def on_msg(_raw: bytes, topic: str = topic) -> None:
            arrivals[topic].append(time.monotonic())

        node.create_subscription(
            message_class(type_name), topic, on_msg, qos_profile_sensor_data, raw=True
        )
    # Each topic is measured over `window` from its own first message: the time a new
    # subscription takes to match its publishers must not count as silence.
    hard_end = max(deadline, time.monotonic() + window) + window
    while time.monotonic() < hard_end:
        rclpy.spin_once(node, timeout_sec=0.02)
        now = time.monotonic()
        if all(a and now - a[0] >= window for a in arrivals.values()):
            break
    return {t: measured_rate(arrivals.get(t, []), window) for t in topics}


def measured_rate(arrivals: list[float], window: float) -> float:
    """Rate (Hz) of the messages that arrived within `window` s of the first one."""
    inside = [t for t in arrivals if t - arrivals[0] <= window] if arrivals else []
    if len(inside) < 2:
        return len(inside) / window
    return (len(inside) - 1) / (inside[-1] - inside[0])


def main(argv: list[str] | None = None) -> None:
    """Check the topics and exit 0 if every one is live."""
    args = parse_args(rclpy.utilities.remove_ros_args(argv if argv is not None else sys.argv)[1:])
    rclpy.init(args=argv)
    node = Node("topic_check")
    ok = False
    try:
        if args.all:
            types = live_topics(node, args.timeout)
            rates = check(node, list(types), args.window, args.window)
            width = max(map(len, types), default=0)
            for topic, rate in rates.items():
                print(f"{topic:<{width}}  {types[topic]:<40} {rate:7.1f} Hz")
            sys.exit(0)
        rates = check(node, args.topics, args.timeout, args.window)
        ok = True
        for topic, rate in rates.items():
            live = rate > 0 and rate >= args.min_rate
            ok &= live
            print(
                f"{'OK  ' if live else 'DEAD'} {topic} {rate:.1f} Hz"
                + ("" if live else f" (need >= {max(args.min_rate, 0.0):g} Hz)")
            )
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(0 if ok else 1)
