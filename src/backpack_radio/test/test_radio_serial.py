"""SerialTransport on a real pseudo-terminal pair, with a test peer that acks; the port vanishes
and reappears under the driver.
"""

from __future__ import annotations

import time

import pytest

from backpack_radio.driver import DriverConfig, LinkError, RadioDriver
from backpack_radio.safety import SafetyConfig, SafetyLayer
from backpack_radio.transports import SerialTransport
from cyborg_common.contract import StimulusKind
from cyborg_common.pulse import Pulse
from cyborg_common.radio_protocol import (
    StimulusBatch,
)
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.pty_peer import PtyPeer

LINK = DriverConfig(
    ack_timeout=0.5,
    link_timeout=1.0,
    command_timeout=2.0,
    heartbeat_period=0.2,
    estop_repeat_period=0.2,
    reconnect_min=0.1,
    reconnect_max=0.4,
)
SAFE = SafetyConfig(
    max_amplitude=2.5, duty_limit=0.5, duty_window=10.0, max_duration=1.0, max_frequency=100.0
)


def run_until(driver: RadioDriver, condition, timeout: float, what: str) -> None:
    def step():
        driver.tick(time.monotonic())
        return condition()

    wait_until(step, timeout, what, poll=0.02)


def test_driver_over_a_pty_survives_the_port_vanishing_and_reappearing(tmp_path):
    port = tmp_path / "ttyBASE"
    peer = PtyPeer(port)
    driver = RadioDriver(LINK, SafetyLayer(SAFE, [0, 1, 2]), SerialTransport(str(port), 115200))
    run_until(driver, lambda: driver.link_up, 10, "link up over the pty")
    driver.submit(Pulse(1, StimulusKind.RIGHT, 2.0, 0.5, 50.0), time.monotonic())
    run_until(driver, lambda: driver.backpacks[1].frames_acked >= 1, 10, "the stimulus acked")
    batch = next(f.body for f in peer.frames if isinstance(f.body, StimulusBatch))
    assert batch.commands[0].backpack_id == 1 and batch.commands[0].amplitude_mv == 2000
    assert driver.backpacks[1].battery_mv == 3700

    peer.vanish()  # the dongle is unplugged
    run_until(
        driver, lambda: not driver.link_up and not driver.open, 10, "link down after the unplug"
    )
    driver.submit(Pulse(1, StimulusKind.LEFT, 2.0, 0.5, 50.0), time.monotonic())
    driver.tick(time.monotonic())
    assert driver.safety.counters[1].refused  # nothing sent or kept during the outage

    peer = PtyPeer(port)  # plugged back in, same name
    try:
        run_until(driver, lambda: driver.link_up, 10, "link up again after the replug")
        driver.submit(Pulse(2, StimulusKind.ACCELERATE, 1.5, 0.3, 50.0), time.monotonic())
        run_until(
            driver,
            lambda: driver.backpacks[2].frames_acked >= 1,
            10,
            "a stimulus acked after the replug",
        )
        sent = [
            c for f in peer.frames if isinstance(f.body, StimulusBatch) for c in f.body.commands
        ]
        assert [c.backpack_id for c in sent] == [2]  # the outage's request was not replayed late
    finally:
        driver.shutdown(time.monotonic())
        peer.vanish()


def test_a_port_another_radio_holds_is_refused_with_a_clear_error(tmp_path):
    port = tmp_path / "ttyBASE"
    peer = PtyPeer(port)
    first, second = SerialTransport(str(port), 115200), SerialTransport(str(port), 115200)
    try:
        first.open()
        with pytest.raises(LinkError, match=f"cannot open {port}"):
            second.open()
        first.close()
        second.open()  # free again
    finally:
        second.close()
        peer.vanish()
