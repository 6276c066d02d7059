"""Parameters as ROS tools show and set them, through rclpy's parameter services from another
process: TGI retuned while it runs (taken on the next round), the tracker's amplitudes set, a bad
value, a read-only value and a raised safety limit refused with the reason."""

from __future__ import annotations

import math

import pytest
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient

from cyborg_common.config import load_defaults
from cyborg_common.contract import PlanMode
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import fill_msg
from cyborg_msgs.msg import PlanRound, SwarmState
from cyborg_test_common.graph_harness import answer, wait_until
from cyborg_test_common.rounds import plans_of
from cyborg_test_common.swarm_factory import swarm
from tgi_planner.factory import build_followers

pytestmark = pytest.mark.graph
WATCHED = 5  # the follower in the middle of the crowd


def crowd(stamp: float):
    """The leader far off and followers 1-9 in a 3 x 3 grid 8 cm apart."""
    cyborgs = [(0, 3.2, 3.2, 0.0)]
    cyborgs += [
        (k, 1.0 + 0.08 * ((k - 1) % 3), 1.0 + 0.08 * ((k - 1) // 3), 0.0) for k in range(1, 10)
    ]
    return swarm(cyborgs, stamp=stamp)


def set_one(client: AsyncParameterClient, name: str, value) -> SetParametersResult:
    response = answer(lambda: client.set_parameters([Parameter(name, value=value)]), f"set {name}")
    return response.results[0]


def test_tgi_is_retuned_while_it_runs_and_the_rest_is_refused_with_the_reason(graph, probe):
    plans = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
    pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    graph.run("tgi_planner", "swarm_planners", "--ros-args", "-p", "followers:=1-9")
    graph.run("backpack_radio", "backpack_radio", "--ros-args", "-p", "transport:=dry_run")
    graph.run("stim_tracker", "stim_tracker")
    planners = AsyncParameterClient(probe.node, "swarm_planners")
    radio = AsyncParameterClient(probe.node, "backpack_radio")
    tracker = AsyncParameterClient(probe.node, "stim_tracker")
    assert all(c.wait_for_services(60) for c in (planners, radio, tracker))
    probe.wait_for_subscribers("/swarm/state", 1, 60)

    # what `ros2 param describe` shows: the range of each check, and what is read-only
    names = ["tgi.free_range", "tgi.free_threshold", "control_rate", "algorithm"]
    described = answer(lambda: planners.describe_parameters(names), "descriptors").descriptors
    free_range, threshold, rate, algorithm = described
    assert (free_range.floating_point_range[0].from_value, free_range.read_only) == (0.0, False)
    assert math.isinf(free_range.floating_point_range[0].to_value)
    assert (threshold.integer_range[0].from_value, threshold.read_only) == (0, False)
    assert rate.read_only and algorithm.read_only and "follower algorithm" in algorithm.description

    stamp = [10.0]

    def watched_after(since: float):
        """The watched follower's newest plan on a state after ``since`` s, once there is one."""
        stamp[0] += 0.1
        pub.publish(fill_msg(SwarmState(), crowd(stamp[0])))
        mine = [p for p in plans_of(plans) if p.cyborg_id == WATCHED and p.stamp > since]
        return mine[-1] if mine else None

    before = wait_until(lambda: watched_after(0.0), 30, "a plan of the crowd", poll=0.05)
    # a threshold that flips its rule: free motion when m_i > M
    count = before.weighted_neighbour_count
    retuned = int(count) if before.mode == PlanMode.FREE_MOTION else int(count) - 1
    result = set_one(planners, "tgi.free_threshold", retuned)
    assert result.successful, result.reason
    since = stamp[0]
    after = wait_until(lambda: watched_after(since), 30, "a plan after the set", poll=0.05)
    assert after.mode != before.mode
    values = {**load_defaults("tgi_planner.yaml", "swarm_planners"), "tgi.free_threshold": retuned}
    core = build_followers("tgi", list(range(1, 10)), SwarmDefinition(size=20), values)
    expected = next(p for p in core.plan(crowd(after.stamp)) if p.cyborg_id == WATCHED)
    assert after.mode == expected.mode

    # refused, each with its reason, and nothing changed
    refused = {
        "tgi.free_range": (1.6, "must be < tgi.sensing_range"),  # the core's own check
        "tgi.free_threshold": (-1, ""),  # outside its integer range (rclpy says so)
        "control_rate": (5.0, "read-only"),
    }
    for name, (value, why) in refused.items():
        result = set_one(planners, name, value)
        assert not result.successful and why in result.reason, (name, result.reason)
    kept = answer(lambda: planners.get_parameters(["tgi.free_threshold"]), "get").values[0]
    assert kept.integer_value == retuned
    # the safety limits cannot be raised while running, the tracker's cap neither; its
    # thresholds and amplitudes within them can change
    result = set_one(radio, "safety.max_amplitude", 5.0)
    assert not result.successful and "read-only" in result.reason, result.reason
    result = set_one(tracker, "tracker.max_amplitude", 2.5)
    assert not result.successful and "read-only" in result.reason, result.reason
    assert set_one(tracker, "tracker.steer_amplitude", 1.5).successful
    result = set_one(tracker, "tracker.theta_threshold", 4.0)  # beyond pi
    assert not result.successful
