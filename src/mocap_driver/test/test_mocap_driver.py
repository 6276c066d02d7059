"""mocap_driver: libmotioncapture's mock system, and its OptiTrack client against a stand-in
NatNet server (cyborg_test_common.natnet_server, real NatNet packets over UDP on loopback),
through SystemSource (pure) and as the node feeding the bridge over real DDS at the system's
rate."""

from __future__ import annotations

import math
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Iterator

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from cyborg_common.ros.qos import RELIABLE
from cyborg_msgs.msg import SwarmState
from cyborg_test_common import ROOT
from cyborg_test_common.graph_harness import ROS2_RUN, wait_until
from cyborg_test_common.natnet_server import body_name, natnet_standin, standing
from mocap_driver.source import (
    SystemFeed,
    SystemSource,
    address_of,
    natnet_server_answers,
    parse_options,
)

OPTITRACK = ROOT / "config" / "mocap_optitrack.yaml"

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
    _x, _y, z, w = frame.orientation.T  # x, y, z, w, as the bridge takes them
    np.testing.assert_allclose(2 * np.arctan2(z, w), 0.1 * np.arange(SIZE), atol=1e-6)


def test_an_unknown_system_is_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match="vicon, optitrack"):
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
    with pytest.raises(ValueError, match=r"must be an IP address, got 'motive.lab'"):
        SystemSource("optitrack", {"hostname": "motive.lab"})
    with pytest.raises(ValueError, match="port_command must be a port number"):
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


def test_a_feed_gives_the_systems_frames_from_its_own_process_and_ends_it():
    feed = SystemFeed("mock", {"rigid_bodies": BODIES})
    try:
        frames = [feed.next_frame(time.monotonic, 10.0) for _ in range(3)]
    finally:
        feed.close()
    assert [f.frame_number for f in frames if f is not None] == [1, 2, 3]
    assert frames[-1].body_names == tuple(f"cyborg{k:02d}" for k in range(SIZE))
    assert not feed._process.is_alive()
    with pytest.raises(ValueError, match="must be an IP address"):  # before any process starts
        SystemFeed("optitrack", {"hostname": "motive.lab"})


def test_a_systems_address_is_named_with_its_port():
    assert address_of("vicon", {"hostname": "10.0.0.5"}) == "10.0.0.5:801"
    assert address_of("vicon", {"hostname": "10.0.0.5:802"}) == "10.0.0.5:802"
    assert address_of("qualisys", {"hostname": "qtm", "port": "22223"}) == "qtm:22223"
    assert address_of("optitrack", {"hostname": "10.0.0.6"}) == "10.0.0.6:1510"
    assert address_of("nokov", {"hostname": "10.0.0.7"}) == "10.0.0.7"


@pytest.fixture
def dead_ends() -> Iterator[dict[str, int]]:
    """Ports on loopback where no mocap system answers: a TCP port nobody listens on, a UDP port
    bound and silent, and a TCP server that accepts and then says nothing."""
    with socket.socket() as probe_port:
        probe_port.bind(("127.0.0.1", 0))
        closed = probe_port.getsockname()[1]
    silent = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    silent.bind(("127.0.0.1", 0))
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    accepted: list[socket.socket] = []

    def accept() -> None:
        while True:
            try:
                accepted.append(listener.accept()[0])
            except OSError:  # closed
                return

    threading.Thread(target=accept, daemon=True).start()
    yield {
        "closed_tcp": closed,
        "silent_udp": silent.getsockname()[1],
        "accepting_tcp": listener.getsockname()[1],
    }
    for s in (silent, listener, *accepted):
        s.close()


def driver_args(system: str, port: int, frame_timeout: float) -> list[str]:
    """The driver's arguments for ``system`` on loopback port ``port``."""
    if system in ("vicon", "vrpn"):
        params = [f"hostname:=127.0.0.1:{port}"]
    else:
        option = "port" if system == "qualisys" else "port_command"
        params = ["hostname:=127.0.0.1", f"options:={option}={port}"]
    params += [f"system:={system}", f"frame_timeout:={frame_timeout:g}"]
    return ["--ros-args", *(a for p in params for a in ("-p", p))]


@pytest.mark.graph
@pytest.mark.parametrize("system", ["vicon", "vrpn", "qualisys", "optitrack"])
def test_a_system_that_does_not_answer_is_an_error_naming_it_not_a_hang(graph, dead_ends, system):
    for kind, port in dead_ends.items():
        driver = graph.run("mocap_driver", "mocap_driver", *driver_args(system, port, 1.5))
        code = driver.popen.wait(timeout=60)  # it hung for over 10 minutes before
        log = driver.output()
        assert code == 1, f"{kind}: {log}"  # a network fault, not a bad parameter
        assert f"{system} at 127.0.0.1:{port}" in log.splitlines()[-1], kind


@pytest.mark.graph
def test_a_bad_address_is_a_bad_parameter():
    args = ["--ros-args", "-p", "system:=optitrack", "-p", "hostname:=motive.lab"]
    r = subprocess.run(
        ["bash", str(ROS2_RUN), "mocap_driver", "mocap_driver", *args],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and "bad parameters" in r.stderr and "IP address" in r.stderr


@pytest.mark.graph
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_ends_the_driver_within_a_second_while_it_waits_on_the_system(
    graph, dead_ends, sig
):
    driver = graph.run(
        "mocap_driver", "mocap_driver", *driver_args("vicon", dead_ends["accepting_tcp"], 60)
    )
    driver.wait_for_output("connecting to vicon", 60)
    time.sleep(1.0)  # in libmotioncapture's connect by now
    start = time.monotonic()
    driver.signal(sig)  # to its process group, as a terminal's Ctrl-C or a launcher does
    code = driver.popen.wait(timeout=30)
    assert time.monotonic() - start < 1.0 and code == 0, driver.output()


@pytest.mark.graph
def test_a_feed_that_stops_is_reported_on_diagnostics_and_recovers(graph, probe):
    diagnostics = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)

    def feed_status() -> DiagnosticStatus | None:
        statuses = [s for d in list(diagnostics) for s in d.status if s.name.endswith("feed")]
        return statuses[-1] if statuses else None

    with natnet_standin(3, 100.0) as server:
        args = ["-p", "system:=optitrack", "-p", "hostname:=127.0.0.1", "-p", "frame_timeout:=1"]
        args += ["-p", f"options:=port_command={server.command_port}"]
        driver = graph.run("mocap_driver", "mocap_driver", "--ros-args", *args)
        driver.wait_for_output("streaming optitrack", 60)
        wait_until(lambda: (s := feed_status()) and s.message == "streaming", 30, "streaming")
        server.process.send_signal(signal.SIGSTOP)  # the system stops sending
        try:
            wait_until(
                lambda: (s := feed_status()) and s.level == DiagnosticStatus.ERROR, 30, "stopped"
            )
            assert feed_status().message.startswith("no rigid body for")
            wait_until(lambda: "no rigid body from optitrack" in driver.output(), 10, "its log")
        finally:
            server.process.send_signal(signal.SIGCONT)
        wait_until(lambda: feed_status().message == "streaming", 30, "streaming again")
        assert driver.running
