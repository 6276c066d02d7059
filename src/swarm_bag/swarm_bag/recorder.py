"""record: write topics to a rosbag2 bag (MCAP, metadata version 9), like ``ros2 bag record``.

    record -a -o DIR                  every topic (but /rosout and /parameter_events)
    record /swarm/state /clock -o DIR
    record -a -o DIR -d 60            a new file every 60 s (``--max-bag-duration``)

Messages are taken raw (CDR bytes, no deserialisation on the recording path) and stamped with
the receive time on the node clock (simulated time with ``use_sim_time``). Topics are
discovered as they appear, with a publisher or a subscription that takes it latched; each is
subscribed with QoS compatible with its publishers (best effort if any publisher is, transient
local if any is latched), or, before it has any, transient local (so an operator's latched goal,
whose publisher comes and goes, is recorded), and the publishers' offered QoS
and the message definitions go into the bag, so Jazzy's ``ros2 bag info/play`` and Foxglove
read it. Chunks are zstd-compressed in the MCAP (storage compression, as Jazzy's plugin wants)
and closed and flushed every ``--flush`` seconds, so after a SIGKILL the file is readable up to
the last complete chunk (the files before it are listed in ``metadata.yaml``; see
:mod:`swarm_bag.writer`). SIGINT and SIGTERM close the bag properly.
"""

from __future__ import annotations

import argparse
import sys
from functools import partial
from pathlib import Path

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import ParameterError
from cyborg_common.topics import RECORDER_NODE

from .ros.discovery import TopicDiscovery, subscription_qos
from .types import typestore
from .writer import BagWriter, WriterError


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
    ap.add_argument(
        "--custom-data",
        nargs="+",
        default=[],
        metavar="KEY=VALUE",
        help="what run this is, into metadata.yaml's custom_data (as ros2 bag record's)",
    )
    args = ap.parse_args(argv)
    if not args.all and not args.topics:
        ap.error("name topics or give -a")
    if args.max_bag_duration < 0 or args.flush <= 0:
        ap.error("--max-bag-duration must be >= 0 and --flush > 0")
    if any("=" not in item for item in args.custom_data):
        ap.error("--custom-data takes KEY=VALUE pairs")
    return args


class Recorder(Node):
    """Records topics raw into a rosbag2 MCAP bag."""

    def __init__(self, args: argparse.Namespace):
        super().__init__(RECORDER_NODE)  # the graph's name for it, with or without a launch file
        try:
            self.writer = BagWriter(
                Path(args.output),
                typestore(),
                args.max_bag_duration,
                dict(item.split("=", 1) for item in args.custom_data),
            )
        except (WriterError, OSError) as exc:
            raise ParameterError(str(exc)) from None
        self.discovery = TopicDiscovery(
            self, None if args.all else set(args.topics), subscribed_too=True
        )
        # wall-time timers: with use_sim_time a held or not yet started /clock must not stop
        # discovery (arena_sim waits for the recorder's subscriptions before it starts the clock)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.2, self._discover, clock=wall)
        self.create_timer(args.flush, self._flush, clock=wall)
        self._discover()
        self.get_logger().info(
            f"recording {'all topics' if args.all else sorted(args.topics)} to {args.output}"
        )

    def _discover(self) -> None:
        for found in self.discovery.new_topics():
            try:
                self.writer.add_topic(
                    found.topic, found.msgtype, [to_bag_qos(q) for q in found.offered]
                )
            except Exception as exc:  # rosbags' type registry: an unknown message definition
                self.get_logger().warning(f"cannot record {found.topic} ({found.msgtype}): {exc}")
                continue
            self.create_subscription(
                found.msg_class,
                found.topic,
                partial(self._write, found.topic),
                subscription_qos(found.offered, found.requested),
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
