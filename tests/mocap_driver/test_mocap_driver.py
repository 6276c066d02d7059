"""mocap_driver: libmotioncapture's mock system, and its OptiTrack client against a stand-in
NatNet server (tests/support/natnet_server.py, real NatNet packets over UDP on loopback), through
SystemSource (pure) and as the node feeding the bridge over real DDS at the system's rate."""

from __future__ import annotations

import math
import socket
import time
from pathlib import Path

import numpy as np
import pytest

from cyborg_common.qos import RELIABLE
from cyborg_msgs.msg import SwarmState
from graph_harness import wait_until
from mocap_driver.source import SystemSource, natnet_server_answers, parse_options
from natnet_server import body_name, natnet_standin, standing

OPTITRACK = Path(__file__).resolve().parents[2] / "config" / "mocap_optitrack.yaml"

SIZE = 20
# the mock's bodies: cyborg k at (0.2 + 0.15 k, 1.0, 0.02) m, cyborg k turned k * 0.1 rad
BODIES = ";".join(
    f"cyborg{k:02d}({0.2 + 0.15 * k},1.0,0.02,{math.cos(k * 0.05)},0,0,{math.sin(k * 0.05)})"
    for k in range(SIZE)
)


def test_the_mock_system_gives_every_body_as_a_frame_stamped_on_receipt():
    source = SystemSource("mock", {"rigid_bodies": BODIES})
    frames = [source.next_frame(time.monotonic) for _ in range(3)]
    assert [f.frame_number for f in frames] == [1, 2, 3]
    assert frames[0].stamp < frames[1].stamp < frames[2].stamp <= time.monotonic()
    frame = frames[-1]
    assert frame.body_names == tuple(f"cyborg{k:02d}" for k in range(SIZE))
    np.testing.assert_allclose(frame.position[:, 0], 0.2 + 0.15 * np.arange(SIZE))
    x, y, z, w = frame.orientation.T  # x, y, z, w, as the bridge takes them
    np.testing.assert_allclose(2 * np.arctan2(z, w), 0.1 * np.arange(SIZE), atol=1e-6)


def test_an_unknown_system_is_refused_naming_the_known_ones():
    with pytest.raises(ConnectionError, match="vicon, optitrack"):
        SystemSource("kinect", {})


@pytest.mark.graph
def test_the_driver_feeds_the_bridge_at_the_systems_rate(graph, probe):
    states = probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    graph.run("mocap_bridge", "mocap_bridge").wait_for_output("bridging", 60)
    graph.run(
        "mocap_driver", "mocap_driver", "--ros-args", "-p", f"rigid_bodies:={BODIES}"
    ).wait_for_output("streaming mock", 60)
    wait_until(lambda: len(states) > 20 and all(states[-1].tracked), 60, "tracked states")
    start, first = time.monotonic(), len(states)
    time.sleep(2.0)
    rate = (len(states) - first) / (time.monotonic() - start)
    assert rate > 50, f"{rate:.0f} Hz of states from the mock's 100 Hz"
    last = states[-1]
    np.testing.assert_allclose(last.x, 0.2 + 0.15 * np.arange(SIZE), atol=1e-6)
    np.testing.assert_allclose(last.heading, 0.1 * np.arange(SIZE), atol=1e-6)


def test_natnet_frames_give_the_tracked_bodies_as_the_server_sent_them():
    with natnet_standin(4, 100.0, untracked=(3,)) as server:
        options = {"hostname": "127.0.0.1", "port_command": str(server.command_port)}
        source = SystemSource("optitrack", options)
        frames = [source.next_frame(time.monotonic) for _ in range(5)]
    assert [f.frame_number for f in frames] == [1, 2, 3, 4, 5]
    frame = frames[-1]
    assert frame.body_names == tuple(body_name(k) for k in range(3))  # cyborg03 is not tracked
    for k in range(3):
        position, orientation, _ = standing(k)
        np.testing.assert_allclose(frame.position[k], position, atol=1e-6)  # float32 on the wire
        np.testing.assert_allclose(frame.orientation[k], orientation, atol=1e-6)


def test_an_optitrack_server_that_does_not_answer_is_an_error_in_seconds_not_a_hang():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:  # bound, never answers
        silent.bind(("127.0.0.1", 0))
        port = silent.getsockname()[1]
        start = time.monotonic()
        with pytest.raises(ConnectionError, match=f"no NatNet server answered at 127.0.0.1:{port}"):
            natnet_server_answers("127.0.0.1", port, timeout=0.3)
        assert time.monotonic() - start < 5.0
    with pytest.raises(ConnectionError, match="must be an IP address, got 'motive.lab'"):
        SystemSource("optitrack", {"hostname": "motive.lab"})
    with pytest.raises(ConnectionError, match="port_command must be a port number"):
        SystemSource("optitrack", {"hostname": "127.0.0.1", "port_command": "fifteen"})


def test_connection_options_are_key_value_pairs():
    assert parse_options(" port_command=1510; interface_ip=10.0.0.2 ;") == {
        "port_command": "1510",
        "interface_ip": "10.0.0.2",
    }
    assert parse_options("") == {}
    with pytest.raises(ValueError, match="key=value, got 'port_command'"):
        parse_options("port_command")


@pytest.mark.graph
def test_the_driver_feeds_the_bridge_from_a_natnet_server_y_up(graph, probe, tmp_path):
    states = probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    with natnet_standin(SIZE, 100.0) as server:
        # the shipped recipe (its /** says Y up to every node) with the stand-in's address
        lab = tmp_path / "optitrack.yaml"
        lab.write_text(
            OPTITRACK.read_text()
            .replace('"192.168.1.10"', '"127.0.0.1"')
            .replace('"port_command=1510"', f'"port_command={server.command_port}"')
        )
        args = ("--ros-args", "--params-file", str(lab))
        graph.run("mocap_bridge", "mocap_bridge", *args).wait_for_output("bridging", 60)
        graph.run("mocap_driver", "mocap_driver", *args).wait_for_output("streaming optitrack", 60)
        wait_until(lambda: len(states) > 20 and all(states[-1].tracked), 60, "tracked states")
        start, first = time.monotonic(), len(states)
        time.sleep(2.0)
        rate = (len(states) - first) / (time.monotonic() - start)
    assert rate > 50, f"{rate:.0f} Hz of states from the stand-in's 100 Hz"
    last = states[-1]  # Motive's (x, up, z) in the arena frame: (x, -z, up)
    np.testing.assert_allclose(last.x, 0.2 + 0.15 * np.arange(SIZE), atol=1e-5)
    np.testing.assert_allclose(last.y, np.full(SIZE, 1.0), atol=1e-5)
    np.testing.assert_allclose(last.heading, 0.1 * np.arange(SIZE), atol=1e-5)
