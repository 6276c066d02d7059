"""mocap_bridge as a process: 20 pose topics (vrpn-style) or one MocapFrame topic in, one swarm
state out; loss, re-acquisition, bad input dropped and counted."""

from __future__ import annotations

import itertools
import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped

from cyborg_common import mocap_frame
from cyborg_common.ros.qos import MOCAP, RELIABLE
from cyborg_common.swarm_state import from_msg
from cyborg_msgs.msg import MocapFrame, SwarmState
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.mocap_feed import MocapFeed, N, truth

pytestmark = pytest.mark.graph


def test_twenty_bodies_become_one_swarm_state_with_loss_and_reacquisition(graph, probe):
    states = probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    bridge = graph.run("mocap_bridge", "mocap_bridge", "--ros-args", "-p", "input:=poses")
    feed = MocapFeed(probe)
    try:
        probe.wait_for_publishers("/swarm/state")

        def latest():
            return from_msg(states[-1]) if states else None

        s = wait_until(
            lambda: (x := latest()) is not None and x.tracked.all() and x, 30, "all 20 tracked"
        )
        assert len(s) == N and s.role[0] == 0 and (s.role[1:] == 1).all()
        stamp_lag = time.time() - s.stamp
        assert 0 <= stamp_lag < 1.0  # stamped on the bridge's (wall) clock when it received
        for k in range(N):
            # a state taken mid-frame holds some bodies' previous frame: each body is at its own
            # pose, received at most about the tracking timeout (0.5 s) before the state
            received = s.last_valid_pose_time[k]
            assert 0 <= s.stamp - received < 0.5
            # the pose it holds was taken (feed time) shortly before it was received
            taken = (s.x[k] - (0.5 + 0.1 * k)) / (0.01 * (k + 1))
            assert 0 <= received - feed.t0 - taken < 0.5
            _x, y, yaw = truth(k, taken)
            assert s.y[k] == pytest.approx(y, abs=1e-6)
            assert s.heading[k] == pytest.approx(yaw, abs=1e-6)
        wait_until(
            lambda: abs(latest().vx[19] - 0.2) < 0.01, 10, "velocity of body 19 near 0.2 m/s"
        )

        # the leader's marker vanishes: untracked within the 0.5 s timeout, last pose kept
        feed.silent.add(0)
        t_lost = time.monotonic()
        lost = wait_until(
            lambda: (x := latest()) is not None and not x.tracked[0] and x, 5, "leader untracked"
        )
        assert (
            time.monotonic() - t_lost < 0.5 + 1.0
        )  # timeout, one publish period, transport, a loaded machine
        assert lost.tracked[1:].all()
        last_x = lost.x[0]
        taken = (last_x - 0.5) / 0.01
        assert 0 <= lost.last_valid_pose_time[0] - feed.t0 - taken < 0.5
        probe.wait_for_messages("/swarm/state", len(states) + 5)  # the marker stays lost a while
        assert latest().x[0] == last_x and not latest().tracked[0]

        # it comes back
        feed.silent.discard(0)
        wait_until(lambda: latest().tracked[0], 5, "leader re-acquired")

        # an all-zero pose (an occluded Vicon body) is dropped and counted, the cyborg stays put
        def zero_pose() -> PoseStamped:
            zero = PoseStamped()
            zero.header.frame_id = "world"
            zero.header.stamp.sec = int(time.time())
            zero.pose.orientation.w = 1.0
            return zero

        sent = [-math.inf]  # s, when the last one went

        def zero_counted():
            # sent again (every 0.5 s, so the body's rate stays) until it is counted: mocap is
            # best effort, and one message may be lost
            if time.monotonic() - sent[0] > 0.5:
                feed.bad[5], sent[0] = zero_pose(), time.monotonic()
            for arr in diags[-3:]:
                for st in arr.status:
                    if st.name == "mocap_bridge: cyborg05":
                        values = {kv.key: kv.value for kv in st.values}
                        if int(values["dropped_zero_pose"]) >= 1:
                            return values
            return None

        values = wait_until(zero_counted, 10, "dropped_zero_pose counted on /diagnostics")
        assert (
            30 <= float(values["rate_hz"]) <= 150
        )  # the feed's ~100 Hz (slower on a loaded machine)
        assert latest().x[5] > 0.5
    finally:
        feed.close()
    assert bridge.stop() == 0
    assert "dropped a pose of cyborg05: zero_pose" in bridge.output()


@pytest.mark.parametrize("out_of_phase", [False, True], ids=["in_phase", "out_of_phase"])
def test_publish_on_frame_gives_one_state_per_mocap_frame(graph, probe, out_of_phase):
    """One state a frame whether the bodies share a frame's stamp or each report at its own
    time in the period (not one state a pose: 2000 a second)."""
    states = probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    graph.run(
        "mocap_bridge",
        "mocap_bridge",
        "--ros-args",
        "-p",
        "publish_on_frame:=true",
        "-p",
        "input:=poses",
    )
    feed = MocapFeed(probe, out_of_phase=out_of_phase)
    try:
        wait_until(
            lambda: len(states) > 5 and from_msg(states[-1]).tracked.all(), 30, "all tracked"
        )
        n0, t0 = len(states), time.monotonic()
        probe.wait_for_messages("/swarm/state", n0 + 100, timeout=10)
        rate = (len(states) - n0) / (time.monotonic() - t0)
        stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in states[n0:]]
    finally:
        feed.close()
    assert 30 < rate < 150, rate  # the feed's ~100 Hz frames (fewer under load), not 20 Hz
    assert len(set(stamps)) == len(stamps)  # each frame once


def test_frame_input_gives_a_state_per_frame_and_drops_a_malformed_frame_whole(graph, probe):
    states = probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    bridge = graph.run("mocap_bridge", "mocap_bridge")  # the default: input frame, on each frame
    pub = probe.publisher("/mocap/frame", MocapFrame, MOCAP)
    probe.wait_for_publishers("/swarm/state")
    wait_until(lambda: pub.get_subscription_count() > 0, 30, "the bridge subscribed /mocap/frame")
    bodies = tuple(f"cyborg{k:02d}" for k in range(N))
    t0 = time.time()

    def frame(number: int) -> MocapFrame:
        poses = [truth(k, 0.01 * number) for k in range(N)]
        shown = mocap_frame.PoseFrame(
            t0 + 0.01 * number,
            number,
            bodies,
            np.array([(x, y, 0.01) for x, y, _ in poses]),
            np.array([(0.0, 0.0, math.sin(a / 2), math.cos(a / 2)) for _, _, a in poses]),
        )
        return mocap_frame.fill_msg(MocapFrame(), shown, "world")

    malformed = frame(150)
    malformed.position = malformed.position[:-3]  # 19 positions for 20 names
    for number in range(1, 301):
        pub.publish(malformed if number == 150 else frame(number))
        time.sleep(0.01)

    def counted():
        for arr in diags[-3:]:
            for st in arr.status:
                values = {kv.key: kv.value for kv in st.values}
                if st.name == "mocap_bridge: input" and values["malformed_frames"] != "0":
                    return values
        return None

    values = wait_until(counted, 10, "the malformed frame counted on /diagnostics")
    assert values["malformed_frames"] == "1"
    probe.wait_for_messages("/swarm/state", 250, timeout=10)
    received = [from_msg(m) for m in list(states)]
    # the frame each state holds, told by body 7's position (it walks 0.08 cm per frame)
    numbers = [round((s.x[7] - truth(7, 0.0)[0]) / (0.01 * 8 * 0.01)) for s in received]
    # one state per well-formed frame (best effort may lose a few), stamped on the bridge's
    # clock, rising
    assert len(set(numbers)) == len(numbers) and 150 not in numbers and len(numbers) >= 250
    assert all(a.stamp < b.stamp for a, b in itertools.pairwise(received))
    last = received[-1]
    assert last.tracked.all() and 0 <= last.stamp - (t0 + 0.01 * numbers[-1]) < 5.0
    x, _y, yaw = truth(7, 0.01 * numbers[-1])
    assert last.x[7] == pytest.approx(x, abs=1e-9) and last.heading[7] == pytest.approx(yaw)
    assert bridge.stop() == 0
    assert "dropped a mocap frame: MocapFrame of 20 bodies needs 60 position" in bridge.output()
