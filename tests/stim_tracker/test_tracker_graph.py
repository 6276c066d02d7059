"""stim_tracker as a process: plans and states in, the expected stimuli out on /swarm/stimulus."""

from __future__ import annotations

import math

import pytest

from cyborg_common.qos import RELIABLE
from cyborg_common.swarm_state import fill_msg
from cyborg_msgs.msg import MotionPlan, Stimulus, SwarmState
from graph_harness import wait_until
from swarm_factory import swarm

pytestmark = pytest.mark.graph


def plan(cid: int, mode: int, orientation: float, target=(2.0, 0.0)) -> MotionPlan:
    m = MotionPlan(cyborg_id=cid, mode=mode, algorithm="tgi", desired_orientation=orientation)
    m.target_position.x, m.target_position.y = target
    return m


def test_plans_and_states_in_stimuli_out(graph, probe):
    stimuli = probe.subscribe("/swarm/stimulus", Stimulus, RELIABLE)
    state_pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    plan_pub = probe.publisher("/swarm/plans", MotionPlan, RELIABLE)
    tracker = graph.run("stim_tracker", "stim_tracker")
    probe.wait_for_subscribers("/swarm/plans")
    probe.wait_for_subscribers("/swarm/state")
    # 1 must turn left (90 deg error), 2 is aligned and slow (accelerate, 0.75 m from its target),
    # 3 moves freely, 4 is untracked, 5 is aligned and fast enough (nothing)
    cyborgs = [
        (1, 1.0, 1.0, 0.0, True, 0.03, 0.0),
        (2, 1.25, 1.0, 0.0, True, 0.0, 0.0),
        (3, 1.0, 2.0, 0.0, True, 0.0, 0.0),
        (4, 2.0, 2.0, 0.0, False, 0.0, 0.0),
        (5, 2.0, 1.0, 0.0, True, 0.2, 0.0),
    ]
    plans = [
        plan(1, MotionPlan.MODE_MOVE_TOWARD_CROWD, math.pi / 2),
        plan(2, MotionPlan.MODE_GO_TO_GOAL, 0.0, target=(2.0, 1.0)),
        plan(3, MotionPlan.MODE_FREE_MOTION, 2.0),
        plan(4, MotionPlan.MODE_MOVE_TOWARD_CROWD, 2.0),
        plan(5, MotionPlan.MODE_FLOCK, 0.1),
    ]

    def feed() -> bool:
        s = swarm(cyborgs, stamp=probe.node.get_clock().now().nanoseconds * 1e-9)
        state_pub.publish(fill_msg(SwarmState(), s))
        for p in plans:
            plan_pub.publish(p)
        return {m.cyborg_id for m in stimuli} >= {1, 2}

    wait_until(feed, 30, "stimuli for cyborgs 1 and 2", poll=0.05)
    # keep feeding for more than a pulse: the pattern repeats, nothing else appears
    n = len(stimuli)
    wait_until(lambda: feed() and len(stimuli) >= n + 2, 30, "repeated stimuli", poll=0.05)
    by_id = {}
    for m in stimuli:
        by_id.setdefault(m.cyborg_id, []).append(m)
    assert set(by_id) == {1, 2}
    left = by_id[1][0]
    assert left.kind == Stimulus.KIND_LEFT and left.amplitude == pytest.approx(2.0)
    assert left.heading_error == pytest.approx(
        math.pi / 2, abs=1e-6
    ) and left.duration == pytest.approx(0.5)
    assert left.pulse_frequency == pytest.approx(50.0)
    accel = by_id[2][0]
    assert accel.kind == Stimulus.KIND_ACCELERATE and accel.amplitude == pytest.approx(
        1.5
    )  # 2 V/m x 0.75 m
    starts = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in by_id[1]]
    # one pulse train at a time (the paper profile has no refractory time)
    assert all(b - a >= 0.5 - 0.01 for a, b in zip(starts, starts[1:]))
    assert tracker.stop() == 0
