"""monitor: a run's progress (simulated time, cyborgs at the goal) until it is over.

    monitor --duration S --goal X Y R [--arrived F] [--quiet]

Follows /clock and /swarm/state (the state the bag records and the metrics read, so a run it
ends has arrived by them too); exits 0 when the simulated duration has passed or when the
leader is in the goal region and ``--arrived`` of the swarm in the goal area
(:mod:`swarm_experiment.arrival`, the batch's rule too), printing why; the goal point follows the
leader's /swarm/goal_in_force (an operator may move it during the run; the leader records every
goal it takes there, so no one need publish the start's), the radius stays. sim_run waits on
it, then stops the graph.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import rclpy
from geometry_msgs.msg import PointStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from tqdm import tqdm

from cyborg_common.contract import Role
from cyborg_common.ros.qos import GOAL_HISTORY, RELIABLE
from cyborg_common.stamps import seconds
from cyborg_common.topics import CLOCK, GOAL_IN_FORCE, STATE
from cyborg_msgs.msg import SwarmState

from .arrival import ARRIVED_FRACTION, arrived, in_goal_area


class Monitor(Node):
    """Follows /clock and the swarm's positions."""

    def __init__(self, args: argparse.Namespace):
        super().__init__("swarm_monitor")
        self.args = args
        self.sim_time = 0.0
        self.at_goal, self.n, self.arrived = 0, 0, False
        self.goal = tuple(args.goal)  # m, x y radius: the region in force
        self.create_subscription(Clock, CLOCK, self._on_clock, 10)
        self.create_subscription(PointStamped, GOAL_IN_FORCE, self._on_goal, GOAL_HISTORY)
        self.create_subscription(SwarmState, STATE, self._on_state, RELIABLE)

    def _on_clock(self, msg: Clock) -> None:
        self.sim_time = seconds(msg.clock)

    def _on_goal(self, msg: PointStamped) -> None:
        self.goal = (msg.point.x, msg.point.y, self.goal[2])

    def _on_state(self, msg: SwarmState) -> None:
        goal = self.goal
        area = in_goal_area(msg.x, msg.y, goal)
        self.n, self.at_goal = len(area), int(area.sum())
        leader = np.asarray(msg.role) == Role.LEADER
        self.arrived = arrived(msg.x, msg.y, goal, leader, self.args.arrived)


def main() -> None:
    """Run the monitor until the run is over."""
    ap = argparse.ArgumentParser(prog="monitor")
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--goal", nargs=3, type=float, required=True)
    ap.add_argument(
        "--arrived",
        type=float,
        default=ARRIVED_FRACTION,
        help="share of the swarm in the goal area, with the leader in the goal region, that ends "
        "the run",
    )
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument(
        "--startup-timeout", type=float, default=60.0, help="s of wall time to wait for /clock"
    )
    args = ap.parse_args(rclpy.utilities.remove_ros_args(sys.argv)[1:])
    rclpy.init(args=sys.argv)
    node = Monitor(args)
    bar = tqdm(
        total=round(args.duration),
        unit="sim s",
        disable=args.quiet,
        mininterval=1.0,
        bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} sim s [{elapsed}] {postfix}",
    )
    reason, start = "interrupted", time.monotonic()
    try:
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.2)
            done = min(round(node.sim_time), bar.total)
            if done != bar.n:
                bar.set_postfix_str(f"in the goal area {node.at_goal}/{node.n}", refresh=False)
                bar.update(done - bar.n)
            if node.sim_time >= args.duration:
                reason = f"duration reached ({args.duration:g} s)"
                break
            if node.arrived:
                reason = (
                    f"swarm arrived at {node.sim_time:.1f} s "
                    f"({node.at_goal}/{node.n} in the goal area)"
                )
                break
            if node.sim_time == 0.0 and time.monotonic() - start > args.startup_timeout:
                reason = "no /clock: is arena_sim running?"
                break
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        bar.close()
        node.destroy_node()
        rclpy.try_shutdown()
    print(f"monitor: {reason}")
    sys.exit(0 if reason.startswith(("duration", "swarm")) else 1)
