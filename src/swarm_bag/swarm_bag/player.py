"""play: publish a bag's messages with their original timing, like ``ros2 bag play``.

    play BAG [--rate R] [--loop] [--topics T ...] [--start-offset S] [--clock] [--delay S]
         [--wait-for-subscribers N] [--ack-timeout S]

Messages go out raw (the recorded CDR bytes) with the QoS they were recorded with (reliable
otherwise). ``--clock`` publishes /clock from the bag's time, so nodes with ``use_sim_time``
run in it; a bag's own /clock topic is then not replayed. Reads rosbag2 bags and lone .mcap
files (swarm_bag.bag); an unreadable bag, or one without the requested topics, is an error.
Without ``--topics``, topics without messages are left out and a topic whose type is not
installed here (a service event of a package this machine lacks) is skipped with a notice. Before
it exits, play waits until every subscriber has acknowledged every message (``ros2 bag play
--wait-for-all-acked``), at most ``--ack-timeout`` s, and says if one did not.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.interfaces import Qos, QosDurability, QosReliability
from rosgraph_msgs.msg import Clock

from cyborg_common.cli import run_cli
from cyborg_common.interfaces import message_class

from .bag import BAG_ERRORS, Bag, BagError


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line's options."""
    ap = argparse.ArgumentParser(prog="play", description="play a bag")
    ap.add_argument("bag")
    ap.add_argument("--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    ap.add_argument("--loop", action="store_true")
    ap.add_argument("--topics", nargs="+", help="only these topics")
    ap.add_argument("--start-offset", type=float, default=0.0, help="s into the bag to start at")
    ap.add_argument("--clock", action="store_true", help="publish /clock from the bag's time")
    ap.add_argument(
        "--delay",
        type=float,
        default=0.0,
        help="s to wait before playing, for subscribers to match",
    )
    ap.add_argument(
        "--wait-for-subscribers",
        type=int,
        default=0,
        metavar="N",
        help="before playing, wait (up to 30 s) until every topic has N matched subscribers",
    )
    ap.add_argument(
        "--ack-timeout",
        type=float,
        default=5.0,
        metavar="S",
        help="s to wait at the end for every subscriber to acknowledge every message (default 5)",
    )
    args = ap.parse_args(argv)
    if args.rate <= 0 or args.start_offset < 0 or args.ack_timeout < 0:
        ap.error("--rate must be > 0 and --start-offset >= 0")
    return args


def qos_for(offered: tuple[Qos, ...]) -> QoSProfile:
    """Reliable unless a recorded publisher was best effort; latched if one was transient local."""
    best_effort = any(q.reliability == QosReliability.BEST_EFFORT for q in offered)
    latched = any(q.durability == QosDurability.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(
        depth=100,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class Player(Node):
    """Publishes a bag's messages with their original timing and QoS."""

    def __init__(self, bag: Bag, args: argparse.Namespace):
        super().__init__("swarm_bag_player")
        self.bag, self.args = bag, args
        asked = args.topics or [t for t, info in bag.topics.items() if info.count > 0]
        topics = [t for t in asked if not (args.clock and t == "/clock")]
        bag.require(topics)
        self.pubs = {}
        self.skipped: list[str] = []
        for t in topics:
            try:
                msg_class = message_class(bag.topics[t].msgtype)
            except (ImportError, AttributeError, ValueError):
                self.skipped.append(t)
                print(
                    f"play: skipping {t} ({bag.topics[t].msgtype}): its type is not installed here",
                    file=sys.stderr,
                )
                continue
            self.pubs[t] = self.create_publisher(msg_class, t, qos_for(bag.topics[t].offered_qos))
        if not self.pubs:
            raise BagError(f"{bag.path}: nothing to play (no installed type among {topics})")
        self.topics = list(self.pubs)
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if args.clock else None
        self.published = 0
        self.unacknowledged: list[str] = []  # topics a subscriber had not acknowledged in time

    def run(self) -> None:
        """Play the bag (once, or until interrupted with --loop)."""
        end = time.monotonic() + self.args.delay
        while rclpy.ok() and time.monotonic() < end:
            rclpy.spin_once(self, timeout_sec=0.05)
        end = time.monotonic() + 30.0
        n = self.args.wait_for_subscribers
        while (
            rclpy.ok()
            and time.monotonic() < end
            and any(p.get_subscription_count() < n for p in self.pubs.values())
        ):
            rclpy.spin_once(self, timeout_sec=0.05)
        while rclpy.ok():
            self._play_once()
            if not self.args.loop:
                break
        self.unacknowledged = [
            t
            for t, pub in self.pubs.items()
            if not pub.wait_for_all_acked(Duration(seconds=self.args.ack_timeout))
        ]

    def _play_once(self) -> None:
        start_ns = None
        wall0 = time.monotonic()
        for rec in self.bag.records(self.topics):
            if start_ns is None:
                start_ns = rec.timestamp + int(self.args.start_offset * 1e9)
            if rec.timestamp < start_ns:
                continue
            due = wall0 + (rec.timestamp - start_ns) * 1e-9 / self.args.rate
            while rclpy.ok() and (delay := due - time.monotonic()) > 0:
                rclpy.spin_once(self, timeout_sec=min(delay, 0.05))
            if not rclpy.ok():
                return
            if self.clock_pub is not None:
                clock = Clock()
                clock.clock.sec, clock.clock.nanosec = divmod(rec.timestamp, 1_000_000_000)
                self.clock_pub.publish(clock)
            self.pubs[rec.topic].publish(rec.data)
            self.published += 1


def main() -> int:
    """Run the player; the exit code."""
    args = parse_args(rclpy.utilities.remove_ros_args(sys.argv)[1:])
    return run_cli("play", lambda: play(args), BAG_ERRORS)


def play(args: argparse.Namespace) -> None:
    """Publish the bag ``args`` name as ``args`` say, and say what was published."""
    bag = Bag(args.bag)
    rclpy.init(args=sys.argv)
    player = None
    try:
        player = Player(bag, args)
        player.run()
        skipped = f"; skipped {', '.join(player.skipped)}" if player.skipped else ""
        print(f"play: {player.published} messages published{skipped}")
        if player.unacknowledged:
            print(
                f"play: not acknowledged by every subscriber within {args.ack_timeout:g} s: "
                f"{', '.join(player.unacknowledged)}",
                file=sys.stderr,
            )
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        if player is not None:
            player.destroy_node()
        rclpy.try_shutdown()
