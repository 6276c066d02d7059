"""record: write topics to a rosbag2 bag (MCAP, metadata version 9), like ``ros2 bag record``.

    record -a -o DIR                  every topic (but /rosout and /parameter_events)
    record /swarm/state /clock -o DIR
    record -a -o DIR -d 60            a new file every 60 s (``--max-bag-duration``)

Messages are taken raw (CDR bytes, no deserialisation on the recording path) and stamped with
the receive time on the node clock (simulated time with ``use_sim_time``). Topics are
discovered as they appear; each is subscribed with QoS compatible with its publishers (best
effort if any publisher is, transient local if any is latched), and the publishers' offered QoS
and the message definitions go into the bag, so Jazzy's ``ros2 bag info/play`` and Foxglove
read it. Chunks are zstd-compressed in the MCAP (storage compression, as Jazzy's plugin wants)
and closed and flushed every ``--flush`` seconds, so after a SIGKILL the file is readable up to
the last complete chunk (the files before it are listed in ``metadata.yaml``; see
:mod:`swarm_bag.writer`). SIGINT and SIGTERM close the bag properly.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from cyborg_common.interfaces import message_class
from cyborg_common.node_main import main_for
from cyborg_common.params import ParameterError

from .types import typestore
from .writer import BagWriter, WriterError

EXCLUDED = {"/rosout", "/parameter_events"}


def to_bag_qos(profile: QoSProfile) -> Qos:
    """A subscription's QoS as a bag's metadata stores it."""

    def time(d) -> QosTime:
        ns = d.nanoseconds
        return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)

    return Qos(
        history=QosHistory(int(profile.history)),
        depth=profile.depth,
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=time(profile.deadline),
        lifespan=time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions,
    )


def subscription_qos(offered: list[QoSProfile]) -> QoSProfile:
    """The QoS that receives from every offering publisher."""
    best_effort = any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in offered)
    latched = any(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1000,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line's options."""
    ap = argparse.ArgumentParser(prog="record", description="record topics to a rosbag2 MCAP bag")
    ap.add_argument("topics", nargs="*", help="topics to record (or -a)")
    ap.add_argument(
        "-a", "--all", action="store_true", help="every topic but /rosout and /parameter_events"
    )
    ap.add_argument(
        "-o", "--output", required=True, help="bag directory to create (must not exist)"
    )
    ap.add_argument(
        "-d",
        "--max-bag-duration",
        type=float,
        default=0.0,
        metavar="S",
        help="start a new file after S seconds of recording (default 0: one file)",
    )
    ap.add_argument(
        "--flush", type=float, default=1.0, help="s between closed, flushed chunks (default 1)"
    )
    args = ap.parse_args(argv)
    if not args.all and not args.topics:
        ap.error("name topics or give -a")
    if args.max_bag_duration < 0 or args.flush <= 0:
        ap.error("--max-bag-duration must be >= 0 and --flush > 0")
    return args


class Recorder(Node):
    """Records topics raw into a rosbag2 MCAP bag."""

    def __init__(self, args: argparse.Namespace):
        super().__init__("swarm_bag_recorder")
        self.wanted = None if args.all else set(args.topics)
        try:
            self.writer = BagWriter(Path(args.output), typestore(), args.max_bag_duration)
        except (WriterError, OSError) as exc:
            raise ParameterError(str(exc)) from None
        self.seen: set[str] = set()  # topics recorded, or skipped with a warning
        # wall-time timers: with use_sim_time a held or not yet started /clock must not stop
        # discovery (arena_sim waits for the recorder's subscriptions before it starts the clock)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.2, self._discover, clock=wall)
        self.create_timer(args.flush, self._flush, clock=wall)
        self._discover()
        self.get_logger().info(
            f"recording {'all topics' if self.wanted is None else sorted(self.wanted)} to "
            f"{args.output}"
        )

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if (
                topic in self.seen
                or topic in EXCLUDED
                or (self.wanted is not None and topic not in self.wanted)
            ):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            self.seen.add(topic)
            msgtype = types[0]
            try:
                msg_class = message_class(msgtype)
            except (ImportError, AttributeError, ValueError):
                self.get_logger().warning(
                    f"cannot record {topic}: its type {msgtype} is not installed here"
                )
                continue
            offered = [p.qos_profile for p in publishers]
            try:
                self.writer.add_topic(topic, msgtype, [to_bag_qos(q) for q in offered])
            except Exception as exc:  # rosbags' type registry: an unknown message definition
                self.get_logger().warning(f"cannot record {topic} ({msgtype}): {exc}")
                continue
            self.create_subscription(
                msg_class,
                topic,
                lambda data, t=topic: self._write(t, data),
                subscription_qos(offered),
                raw=True,
            )

    def _write(self, topic: str, data: bytes) -> None:
        self.writer.write(topic, self.get_clock().now().nanoseconds, data)

    def _flush(self) -> None:
        self.writer.flush()
        if (
            self.writer.failed is not None
        ):  # the recorder runs on, so that it stops cleanly when told
            self.get_logger().error(
                f"cannot write to the bag: {self.writer.failed}; recording stopped, "
                f"{self.writer.lost} messages lost so far",
                throttle_duration_sec=5.0,
            )

    def destroy_node(self) -> None:
        """Close the bag, then the node."""
        if getattr(self, "writer", None) is not None and not self.writer.closed:
            try:
                self.writer.close()
            except OSError as exc:  # metadata.yaml could not be written
                self.get_logger().error(f"the bag's metadata could not be written: {exc}")
            lost = (
                f", {self.writer.lost} lost to write errors ({self.writer.failed})"
                if self.writer.failed
                else ""
            )
            self.get_logger().info(
                f"bag closed: {self.writer.message_count} messages "
                f"in {len(self.writer.files)} file(s){lost}"
            )
        super().destroy_node()


def main() -> None:
    """Run the recorder."""
    args = parse_args(rclpy.utilities.remove_ros_args(sys.argv)[1:])
    main_for(lambda: Recorder(args))
