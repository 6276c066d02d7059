"""arena_sim's simulated base station over real UDP sockets on loopback."""

from __future__ import annotations

import socket

import pytest

from arena_sim.base_station import BaseStation, BaseStationParams, StopCommand, UdpBaseStation
from cyborg_common.radio_protocol import (
    Ack,
    AckResult,
    AddressMode,
    Channel,
    Frame,
    FrameDecoder,
    Heartbeat,
    StimState,
    StimulusBatch,
    StimulusCommand,
    StopAll,
    Telemetry,
    encode,
)
from cyborg_test_common.graph_harness import wait_until


@pytest.fixture
def driver():
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(2.0)
    yield sock
    sock.close()


@pytest.fixture
def station(driver):
    s = UdpBaseStation(
        "127.0.0.1",
        0,
        BaseStation(
            4,
            BaseStationParams(
                telemetry_period=1.0,
                battery_start=4.1,
                battery_drain_per_pulse=0.01,
                battery_drain_per_second=0.001,
            ),
        ),
        driver.getsockname()[1],
    )
    yield s
    s.close()


def receive(sock, decoder: FrameDecoder) -> list[Frame]:
    data, _ = sock.recvfrom(65535)
    return decoder.feed(data)


def test_frames_are_acked_commands_returned_and_telemetry_reported(station, driver):
    batch = StimulusBatch(
        (
            StimulusCommand(1, Channel.CERCI, 2000, 500, 50),
            StimulusCommand(9, Channel.TURN_LEFT, 2000, 500, 50),
        )
    )
    driver.sendto(encode(Frame(41, batch)), ("127.0.0.1", station.port))
    commands = wait_until(lambda: station.poll(now=10.0), 5, "the batch at the base station")
    assert [c.backpack_id for c in commands] == [1]  # backpack 9 does not exist
    decoder, frames = FrameDecoder(), []
    while not any(isinstance(f.body, Telemetry) for f in frames):
        frames += receive(driver, decoder)
    ack = next(f.body for f in frames if isinstance(f.body, Ack))
    assert ack.acked_sequence == 41 and ack.result is AckResult.UNKNOWN_BACKPACK
    telemetry = {f.body.backpack_id: f.body for f in frames if isinstance(f.body, Telemetry)}
    assert set(telemetry) == {0, 1, 2, 3}
    assert telemetry[1].stim_state is StimState.CERCI and telemetry[0].stim_state is StimState.IDLE
    assert telemetry[1].battery_mv == round((4.1 - 0.01 - 0.01) * 1000)
    assert telemetry[1].last_sequence == 41


def test_stop_all_broadcast_and_unicast(station, driver):
    driver.sendto(
        encode(Frame(1, StopAll()))
        + encode(Frame(2, StopAll(), AddressMode.UNICAST, 2))
        + encode(Frame(3, Heartbeat(5))),
        ("127.0.0.1", station.port),
    )
    commands = wait_until(lambda: station.poll(now=0.0), 5, "the stop-all frames")
    assert commands == [StopCommand(None), StopCommand([2])]
    acks = []
    decoder = FrameDecoder()
    while len(acks) < 3:
        acks += [f.body.acked_sequence for f in receive(driver, decoder) if isinstance(f.body, Ack)]
    assert acks == [1, 2, 3]


def test_only_loopback_is_served():
    with pytest.raises(ValueError, match="loopback only"):
        UdpBaseStation("0.0.0.0", 0, BaseStation(4, BaseStationParams(1.0, 4.1, 0.0, 0.0)), 1)


def test_only_the_configured_driver_is_answered_and_the_port_is_not_shared(station, driver):
    # a second process cannot bind the station's port (no SO_REUSEADDR) and take its frames
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as thief:
        thief.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        with pytest.raises(OSError):
            thief.bind(("127.0.0.1", station.port))
    with pytest.raises(OSError, match=f"cannot bind UDP 127.0.0.1:{station.port}"):
        UdpBaseStation("127.0.0.1", station.port, BaseStation(4, station.station.params), 1)
    # another local sender is neither served nor answered; the driver still is
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as other:
        other.bind(("127.0.0.1", 0))
        other.settimeout(0.3)
        other.sendto(encode(Frame(7, StopAll())), ("127.0.0.1", station.port))
        wait_until(
            lambda: not station.poll(now=1.0) and station.foreign_dropped == 1,
            5,
            "the foreign frame dropped",
        )
        driver.sendto(encode(Frame(8, StopAll())), ("127.0.0.1", station.port))
        assert wait_until(lambda: station.poll(now=2.0), 5, "the driver's stop-all")
        with pytest.raises(socket.timeout):
            other.recvfrom(65535)  # no ack, no telemetry to the other sender
    decoder, acks = FrameDecoder(), []
    while not acks:  # telemetry datagrams come first
        acks = [f.body.acked_sequence for f in receive(driver, decoder) if isinstance(f.body, Ack)]
    assert acks == [8]
