"""stim_tracker as a process: plans and states in, the expected stimuli out on /swarm/stimulus, a
round's pulses in one message; a non-finite plan and a malformed round dropped and counted."""

from __future__ import annotations

import itertools
import math
from array import array

import pytest
from diagnostic_msgs.msg import DiagnosticArray

from cyborg_common.contract import PlanMode, StimulusKind
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm_state import fill_msg
from cyborg_msgs.msg import PlanRound, StimulusRound, SwarmState
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.rounds import plan_round_msg, pulses_of
from cyborg_test_common.swarm_factory import swarm

pytestmark = pytest.mark.graph


def test_plans_and_states_in_stimuli_out(graph, probe):
    rounds = probe.subscribe("/swarm/stimulus", StimulusRound, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    state_pub = probe.publisher("/swarm/state", SwarmState, RELIABLE)
    plan_pub = probe.publisher("/swarm/plans", PlanRound, RELIABLE)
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
    plans = plan_round_msg(
        [
            (1, PlanMode.MOVE_TOWARD_CROWD, math.pi / 2, (2.0, 0.0)),
            (2, PlanMode.GO_TO_GOAL, 0.0, (2.0, 1.0)),
            (3, PlanMode.FREE_MOTION, 2.0, (2.0, 0.0)),
            (4, PlanMode.MOVE_TOWARD_CROWD, 2.0, (2.0, 0.0)),
            (5, PlanMode.FLOCK, 0.1, (2.0, 0.0)),
            (6, PlanMode.MOVE_TOWARD_CROWD, math.nan, (2.0, 0.0)),  # dropped and counted
        ]
    )
    malformed = plan_round_msg([(1, PlanMode.MOVE_TOWARD_CROWD, 0.0, (2.0, 0.0))])
    malformed.target_y = array("d")  # its arrays disagree: the whole round is dropped, counted

    def feed() -> bool:
        s = swarm(cyborgs, stamp=probe.node.get_clock().now().nanoseconds * 1e-9)
        state_pub.publish(fill_msg(SwarmState(), s))
        plan_pub.publish(plans)
        plan_pub.publish(malformed)
        return {p.pulse.cyborg_id for p in pulses_of(rounds)} >= {1, 2}

    wait_until(feed, 30, "stimuli for cyborgs 1 and 2", poll=0.05)
    # keep feeding for more than a pulse: the pattern repeats, nothing else appears
    n = len(pulses_of(rounds))
    wait_until(
        lambda: feed() and len(pulses_of(rounds)) >= n + 2, 30, "repeated stimuli", poll=0.05
    )
    by_id: dict[int, list] = {}
    for stamped in pulses_of(rounds):
        by_id.setdefault(stamped.pulse.cyborg_id, []).append(stamped)
    assert set(by_id) == {1, 2}
    left = by_id[1][0].pulse
    assert left.kind == StimulusKind.LEFT and left.amplitude == pytest.approx(2.0)
    assert left.heading_error == pytest.approx(math.pi / 2, abs=1e-6)
    assert left.duration == pytest.approx(0.5) and left.pulse_frequency == pytest.approx(50.0)
    accel = by_id[2][0].pulse
    assert accel.kind == StimulusKind.ACCELERATE
    assert accel.amplitude == pytest.approx(1.5)  # 2 V/m x 0.75 m
    # one round a message: the pulses of one decision share theirs
    assert len(rounds) < len(pulses_of(rounds))
    starts = [stamped.stamp for stamped in by_id[1]]
    # one pulse train at a time (the paper profile has no refractory time)
    assert all(b - a >= 0.5 - 0.01 for a, b in itertools.pairwise(starts))

    def dropped() -> dict[str, int] | None:
        for d in reversed(list(diags)):
            for st in d.status:
                if st.name.endswith("planners"):
                    return {
                        kv.key: int(kv.value) for kv in st.values if kv.key.startswith("dropped")
                    }
        return None

    wait_until(
        lambda: (v := dropped()) and v["dropped_plans"] >= 1 and v["dropped_rounds"] >= 1,
        30,
        "the NaN plan and the malformed round counted",
    )
    assert tracker.stop() == 0
