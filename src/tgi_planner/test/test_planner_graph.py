"""Planner processes fed a swarm state publish the plans the pure core computes."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from cyborg_common.config import load_defaults
from cyborg_common.contract import PlanMode
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import fill_msg
from cyborg_msgs.msg import PlanRound, SwarmState
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.rounds import PlanRow, plans_of
from cyborg_test_common.swarm_factory import swarm
from tgi_planner.factory import build_followers, build_leader

pytestmark = pytest.mark.graph


def scene(stamp: float):
    # A leader ahead, a crowd of followers behind it, one straggler: a mix of FM and MTC.
    cyborgs = [(0, 1.6, 1.75, 0.0)]
    cyborgs += [(k, 1.0 + 0.08 * (k % 3), 1.6 + 0.08 * (k // 3), 0.3 * k) for k in range(1, 10)]
    cyborgs += [(k, 0.3 + 0.1 * k, 0.5, -1.0) for k in range(10, 20)]
    return swarm(cyborgs, stamp=stamp)


def defaults(section: str):
    return load_defaults("tgi_planner.yaml", section)


def test_planner_processes_publish_the_core_plans(graph, probe):
    plans = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
    pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    graph.run(
        "tgi_planner",
        "follower_planner",
        "--ros-args",
        "-p",
        "follower_id:=3",
        "-r",
        "__node:=follower_planner_03",
    )
    graph.run(
        "tgi_planner",
        "swarm_planners",
        "--ros-args",
        "-p",
        "followers:=1-2,10-19",
        "-p",
        "tgi.free_threshold:=4",
    )
    graph.run("tgi_planner", "leader_planner")
    probe.wait_for_subscribers("/swarm/state", count=3, timeout=60)  # follower, host, leader

    stamp = [100.0]

    def publish_and_count() -> bool:
        stamp[0] += 0.05
        pub.publish(fill_msg(SwarmState(), scene(stamp[0])))
        return {p.cyborg_id for p in plans_of(plans)} >= {0, 1, 2, 3} | set(range(10, 20))

    wait_until(publish_and_count, 60, "plans from every planner", poll=0.05)

    swarm_def = SwarmDefinition(size=20)
    checked = set()
    for msg in plans_of(plans):
        state = scene(msg.stamp)
        if msg.cyborg_id == 0:
            v = defaults("leader_planner")
            expected = build_leader(0, v).plan(state)
        else:
            v = defaults("follower_planner" if msg.cyborg_id == 3 else "swarm_planners")
            if msg.cyborg_id != 3:
                v["tgi.free_threshold"] = 4  # the override given to swarm_planners
            (expected,) = build_followers("tgi", [msg.cyborg_id], swarm_def, v).plan(state)
        assert msg.mode == expected.mode, msg.cyborg_id
        assert msg.algorithm == expected.algorithm
        assert (
            msg.target_cyborg_id == expected.target_cyborg_id
            and msg.target_sector == expected.target_sector
        )
        assert msg.weighted_neighbour_count == pytest.approx(expected.weighted_neighbour_count)
        if expected.desired_velocity is not None:
            np.testing.assert_allclose(msg.desired_velocity, expected.desired_velocity)
            assert msg.desired_orientation == pytest.approx(expected.desired_heading)
        checked.add(msg.cyborg_id)
    modes = {p.mode for p in plans_of(plans)}
    assert PlanMode.FREE_MOTION in modes and PlanMode.MOVE_TOWARD_CROWD in modes
    assert PlanMode.GO_TO_GOAL in modes
    # a round a message: swarm_planners' twelve followers share theirs
    assert any(len(msg.cyborg_id) == 12 for msg in list(plans))
    assert checked >= {0, 1, 2, 3} | set(range(10, 20))


def test_no_plans_without_new_states(graph, probe):
    plans = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
    pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    graph.run("tgi_planner", "follower_planner", "--ros-args", "-p", "follower_id:=12")
    probe.wait_for_subscribers("/swarm/state")
    # A first state until its plan is here: the plans' publisher has matched the probe (seeing
    # the publisher is not enough; two loaded test processes lost the first plan so) ...
    wait_until(
        lambda: (
            pub.publish(fill_msg(SwarmState(), scene(4.0)))
            or any(p.header.stamp.sec == 4 for p in list(plans))
        ),
        20,
        "the plan for a first state",
        poll=0.05,
    )
    # ... then the same state (same stamp) for 1.5 s, about 15 control ticks at 10 Hz ...
    start = time.monotonic()
    wait_until(
        lambda: pub.publish(fill_msg(SwarmState(), scene(5.0))) or time.monotonic() - start > 1.5,
        10,
        "1.5 s of repeated states",
        poll=0.02,
    )
    # ... then a new one: once its plan is here, every plan made on the old one is here too.
    wait_until(
        lambda: (
            pub.publish(fill_msg(SwarmState(), scene(6.0)))
            or any(p.header.stamp.sec == 6 for p in list(plans))
        ),
        20,
        "the plan for the new state",
        poll=0.05,
    )
    assert sum(p.header.stamp.sec == 5 for p in list(plans)) == 1


@pytest.mark.parametrize(
    "args, message",
    [
        (["-p", "follower_id:=0"], "follower_id must be a follower's id"),
        (
            ["-p", "follower_id:=4", "-p", "tgi.free_range:=2.0"],
            "'tgi.free_range' = 2.0 is invalid: must be < tgi.sensing_range",
        ),
        (["-p", "follower_id:=4", "-p", "algorithm:=magic"], "'algorithm' = 'magic' is invalid"),
        (["-p", "follower_id:=4", "-p", "tgi.sectors:=1"], "'tgi.sectors' = 1 is invalid"),
        (["-p", "follower_id:=4.5"], "'follower_id' = 4.5 has the wrong type: must be an integer"),
        (
            ["-p", "follower_id:=4", "-p", "tgi.sectors:=18.0"],
            "'tgi.sectors' = 18.0 has the wrong type",
        ),
    ],
)
def test_bad_parameters_stop_the_planner_with_a_clear_error(graph, args, message):
    proc = graph.run("tgi_planner", "follower_planner", "--ros-args", *args)
    assert proc.wait(timeout=30) == 2
    assert message in proc.output() and "Traceback" not in proc.output()


def test_leader_takes_a_new_goal_from_the_topic(graph, probe):
    from geometry_msgs.msg import PointStamped

    from cyborg_common.ros.qos import LATCHED

    plans = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
    state_pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    goal_pub = probe.publisher("/swarm/goal", PointStamped, LATCHED)
    graph.run("tgi_planner", "leader_planner")
    probe.wait_for_subscribers("/swarm/goal")
    goal = PointStamped()
    goal.point.x, goal.point.y = 1.6, 3.0  # straight up from the leader at (1.6, 1.75)
    goal_pub.publish(goal)
    stamp = [0.0]

    def heading_north() -> bool:
        stamp[0] += 0.05
        state_pub.publish(fill_msg(SwarmState(), scene(stamp[0])))
        return any(
            p.cyborg_id == 0 and abs(p.desired_orientation - math.pi / 2) < 1e-6
            for p in plans_of(plans)
        )

    wait_until(heading_north, 30, "a leader plan toward the new goal", poll=0.05)


def test_gather_followers_are_called_to_the_leaders_point_once_its_plans_say_it_is_there(
    graph, probe
):
    plans = probe.subscribe("/swarm/plans", PlanRound, RELIABLE)
    pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    # the leader at its goal (2, 1), seven followers resting 0.7 m off it (m_i > M), connected,
    # outside the goal region (0.4 m)
    crowd = [(k, 1.35 + 0.02 * (k % 3), 1.0 + 0.02 * (k // 3), 0.0) for k in range(1, 8)]
    state = [(0, 2.05, 1.0, 0.0), *crowd]  # 5 cm off its goal point: steered, not holding
    graph.run(
        "tgi_planner",
        "swarm_planners",
        "--ros-args",
        "-p",
        "algorithm:=tgi_gather",
        "-p",
        "swarm.size:=8",
    )
    probe.wait_for_subscribers("/swarm/state", timeout=60)
    stamp = [100.0]

    def publish_until(done) -> bool:
        stamp[0] += 0.05
        pub.publish(fill_msg(SwarmState(), swarm(state, stamp=stamp[0])))
        return done()

    def follower_plans() -> list[PlanRow]:
        return [p for p in plans_of(plans) if p.cyborg_id == 1]

    # nothing announced yet: the relay's rule, free motion in the connected crowd
    wait_until(lambda: publish_until(lambda: len(follower_plans()) >= 3), 60, "plans", poll=0.05)
    assert {p.mode for p in follower_plans()} == {PlanMode.FREE_MOTION}
    graph.run(
        "tgi_planner",
        "leader_planner",
        "--ros-args",
        "-p",
        "goal.position:=[2.0, 1.0]",
        "-p",
        "swarm.size:=8",
    ).wait_for_output("leading to", 60)

    def called() -> bool:
        return any(
            p.mode == PlanMode.GO_TO_GOAL and p.target == (2.0, 1.0) for p in follower_plans()
        )

    wait_until(lambda: publish_until(called), 60, "the crowd called to the goal", poll=0.05)
