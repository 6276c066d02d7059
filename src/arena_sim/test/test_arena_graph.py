"""arena_sim as a process: mocap frames at the configured rate with the configured gaps (one
MocapFrame per frame by default, a PoseStamped per body with layout poses), radio frames over UDP
move a simulated insect, /clock faster than wall time at real_time_factor 5.
"""

from __future__ import annotations

import contextlib
import socket
import time

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from cyborg_common import mocap_frame
from cyborg_common.radio_protocol import (
    Ack,
    Channel,
    Frame,
    FrameDecoder,
    StimulusBatch,
    StimulusCommand,
    encode,
)
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm_state import from_msg
from cyborg_msgs.msg import ArenaEvent, MocapFrame, SwarmState
from cyborg_test_common.graph_harness import wait_until
from swarm_experiment.sim_run import free_udp_port, free_udp_ports

pytestmark = pytest.mark.graph

# Best effort like the mocap publishers, but a deep queue so a probe starved of CPU by the
# other processes does not overwrite frames before it takes them.
MOCAP_PROBE = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT
)


def seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def test_mocap_rate_gaps_and_radio_path(graph, probe):
    port, radio_port = free_udp_ports(2)
    frames = probe.subscribe("/mocap/frame", MocapFrame, MOCAP_PROBE)
    truth = probe.subscribe("/arena/truth", SwarmState, RELIABLE)
    probe.subscribe("/arena/events", ArenaEvent, RELIABLE)
    sim = graph.run(
        "arena_sim",
        "arena_sim",
        "--ros-args",
        "-p",
        f"base_station.port:={port}",
        "-p",
        f"base_station.driver_port:={radio_port}",
        "-p",
        "mocap.scripted_occlusions:=cyborg03@6+1.5",
        "-p",
        "mocap.occlusion_rate:=0.0",
        "-p",
        "seed:=4",
    )
    # (discovery takes a second or two of simulated time: the scenario starts later)
    wait_until(lambda: truth and seconds(truth[-1].header.stamp) > 9.0, 60, "9 s of simulated time")

    # 100 Hz on the simulated clock (stamps on the 10 ms grid; best-effort delivery to a loaded
    # probe may lose a few of the 400 frames, seen once: 387), and cyborg03 absent for [6, 7.5) s
    shown = [mocap_frame.from_msg(m) for m in list(frames)]
    stamps = {
        b: np.array([f.stamp for f in shown if b in f.body_names]) for b in ("cyborg00", "cyborg03")
    }
    lead = stamps["cyborg00"]
    lead = lead[(lead >= 5.0) & (lead < 9.0)]
    assert len(lead) >= 380 and np.median(np.diff(lead)) == pytest.approx(0.01, abs=1e-6)
    assert np.allclose(np.round(lead * 100), lead * 100, atol=1e-4)
    occluded = stamps["cyborg03"]
    assert not np.any((occluded >= 6.0) & (occluded < 7.5))
    assert np.any((occluded > 5.5) & (occluded < 6.0)) and np.any(
        (occluded >= 7.5) & (occluded < 8.0)
    )
    assert all(np.all(np.abs(f.position[:, 0]) > 0.01) for f in shown)  # never a zero pose
    numbers = np.array([f.frame_number for f in shown])
    assert np.array_equal(numbers, np.round(np.array([f.stamp for f in shown]) * 100))

    # a cercal pulse over UDP to an insect free to respond: acked, and the insect runs (responses
    # are not certain, p ~ 0.85, so the pulse is repeated each second until one comes)
    latest = truth[-1]
    target = int(
        next(
            i
            for i, c in enumerate(latest.condition)
            if c in (SwarmState.CONDITION_WALKING, SwarmState.CONDITION_RESTING)
        )
    )
    t_sent = seconds(latest.header.stamp)
    acked: set[int] = set()

    def responding():
        for msg in truth:
            if (
                seconds(msg.header.stamp) > t_sent
                and msg.condition[target] == SwarmState.CONDITION_RESPONDING
            ):
                return from_msg(msg)
        return None

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as radio:
        radio.bind(("127.0.0.1", radio_port))  # the driver address the station answers
        radio.settimeout(0.1)
        decoder, running, seq = FrameDecoder(), None, 0
        deadline = time.monotonic() + 30
        while running is None and time.monotonic() < deadline:
            seq += 1
            radio.sendto(
                encode(
                    Frame(
                        seq, StimulusBatch((StimulusCommand(target, Channel.CERCI, 2500, 500, 50),))
                    )
                ),
                ("127.0.0.1", port),
            )
            t_next = time.monotonic() + 1.0
            while time.monotonic() < t_next and running is None:
                with contextlib.suppress(socket.timeout):
                    acked |= {
                        f.body.acked_sequence
                        for f in decoder.feed(radio.recvfrom(65535)[0])
                        if isinstance(f.body, Ack)
                    }
                running = responding()
    assert acked >= {1}, "the base station acks every frame"
    assert running is not None, f"cyborg{target:02d} never responded to {seq} cercal pulses"
    assert running.speed[target] > 0.03
    assert (
        len(truth[-1].responsiveness) == 20 and truth[-1].responsiveness[target] < 1.0
    )  # habituation
    assert sim.stop() == 0


def test_clock_runs_faster_than_wall_time_at_rtf_5(graph, probe):
    clock = probe.subscribe("/clock", Clock, 10)
    graph.run(
        "arena_sim",
        "arena_sim",
        "--ros-args",
        "-p",
        "real_time_factor:=5.0",
        "-p",
        f"base_station.port:={free_udp_port()}",
    )
    probe.wait_for_messages("/clock", 5, timeout=60)
    t0_sim, t0_wall = seconds(clock[-1].clock), time.monotonic()
    wait_until(lambda: time.monotonic() - t0_wall > 3.0, 10, "3 s of wall time", poll=0.1)
    rate = (seconds(clock[-1].clock) - t0_sim) / (time.monotonic() - t0_wall)
    assert rate > 3.0, f"/clock advanced {rate:.2f} x wall time"


def test_world_holds_at_zero_until_every_mocap_topic_has_its_subscribers(graph, probe):
    clock = probe.subscribe("/clock", Clock, 10)
    first = probe.subscribe("/mocap/cyborg00/pose", PoseStamped, MOCAP_PROBE)
    sim = graph.run(
        "arena_sim",
        "arena_sim",
        "--ros-args",
        "-p",
        "swarm.size:=2",
        "-p",
        "mocap.layout:=poses",
        "-p",
        "start.mocap_subscribers:=1",
        "-p",
        f"base_station.port:={free_udp_port()}",
    )
    # once the probe's cyborg00 subscription is matched, cyborg01 alone holds the world (reported
    # every 5 s)
    sim.wait_for_output("holding at t = 0: 1 mocap topics (first /mocap/cyborg01/pose)", timeout=30)
    assert not clock and not first
    second = probe.subscribe("/mocap/cyborg01/pose", PoseStamped, MOCAP_PROBE)
    sim.wait_for_output("world started", timeout=30)
    probe.wait_for_messages("/mocap/cyborg01/pose", 10, timeout=30)
    # both were matched before the first step: the first frames, stamped from t = 0, reach them
    assert min(seconds(m.header.stamp) for m in first) < 0.1
    assert min(seconds(m.header.stamp) for m in second) < 0.1
    assert sim.stop() == 0
