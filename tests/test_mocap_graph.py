"""mocap_bridge as a process: 20 pose topics (vrpn-style) or one MocapFrame topic in, one swarm
state out; loss, re-acquisition, bad input dropped and counted."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped

from cyborg_common import mocap_frame
from cyborg_common.qos import MOCAP, RELIABLE
from cyborg_common.swarm_state import from_msg
from cyborg_msgs.msg import MocapFrame, SwarmState
from graph_harness import wait_until

pytestmark = pytest.mark.graph
N = 20


def truth(k: int, t: float) -> tuple[float, float, float]:
    """Body k walks along +x at 1 cm/s per id step, facing 0.1 k rad."""
    return 0.5 + 0.1 * k + 0.01 * (k + 1) * t, 0.5 + 0.1 * k, 0.1 * k


class MocapFeed:
    """Publishes PoseStamped for every body at 100 Hz (stamps on the test's clock) on its own
    thread."""

    def __init__(self, probe, pattern: str = "/mocap/{body}/pose"):
        self.pubs = [
            probe.publisher(pattern.format(body=f"cyborg{k:02d}"), PoseStamped, MOCAP)
            for k in range(N)
        ]
        self.silent: set[int] = set()
        self.bad: dict[int, PoseStamped] = {}
        self.t0 = time.time()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(0.01):
            now = time.time()
            for k, pub in enumerate(self.pubs):
                if k in self.silent:
                    continue
                msg = self.bad.pop(k, None) or self.pose(k, now)
                pub.publish(msg)

    def pose(self, k: int, now: float) -> PoseStamped:
        x, y, yaw = truth(k, now - self.t0)
        msg = PoseStamped()
        msg.header.frame_id = "world"
        msg.header.stamp.sec, msg.header.stamp.nanosec = int(now), int((now % 1) * 1e9)
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        return msg

    def close(self) -> None:
        self._stop.set()
        self._thread.join()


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
        assert 0 <= stamp_lag < 1.0  # stamped with pose time (the feed's clock), not anything else
        for k in range(N):
            # a state taken mid-frame holds some bodies' previous frame: each body is at its own
            # pose
            # time, which for a tracked body is at most about the tracking timeout (0.5 s) old
            assert 0 <= s.stamp - s.last_valid_pose_time[k] < 0.5
            x, y, yaw = truth(k, s.last_valid_pose_time[k] - feed.t0)
            assert s.x[k] == pytest.approx(x, abs=1e-4) and s.y[k] == pytest.approx(y, abs=1e-6)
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
        assert truth(0, lost.last_valid_pose_time[0] - feed.t0)[0] == pytest.approx(
            last_x, abs=1e-6
        )
        probe.wait_for_messages("/swarm/state", len(states) + 5)  # the marker stays lost a while
        assert latest().x[0] == last_x and not latest().tracked[0]

        # it comes back
        feed.silent.discard(0)
        wait_until(lambda: latest().tracked[0], 5, "leader re-acquired")

        # an all-zero pose (an occluded Vicon body) is dropped and counted, the cyborg stays put
        zero = PoseStamped()
        zero.header.stamp.sec = int(time.time()) + 1
        zero.pose.orientation.w = 1.0
        feed.bad[5] = zero

        def zero_counted():
            for arr in diags[-3:]:
                for st in arr.status:
                    if st.name == "mocap_bridge: cyborg05":
                        values = {kv.key: kv.value for kv in st.values}
                        if values["dropped_zero_pose"] == "1":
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


def test_publish_on_frame_gives_one_state_per_mocap_frame(graph, probe):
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
    feed = MocapFeed(probe)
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
    stamps = [round((s.stamp - t0) * 100) for s in received]
    # one state per well-formed frame, each stamped with its frame (best effort may lose a few)
    assert len(set(stamps)) == len(stamps) and 150 not in stamps and len(stamps) >= 250
    last = received[-1]
    assert last.tracked.all()
    x, y, yaw = truth(7, last.stamp - t0)
    assert last.x[7] == pytest.approx(x, abs=1e-9) and last.heading[7] == pytest.approx(yaw)
    assert bridge.stop() == 0
    assert "dropped a mocap frame: MocapFrame of 20 bodies needs 60 position" in bridge.output()
