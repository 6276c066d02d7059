"""backpack_radio's safety layer and driver logic against a fake base station (no ROS, no OS)."""

from __future__ import annotations

import itertools
import math

import pytest

from backpack_radio.driver import DriverConfig, LinkError, RadioDriver, StopReason
from backpack_radio.safety import Admitted, Refusal, SafetyConfig, SafetyLayer
from cyborg_common.contract import MAX_AMPLITUDE_V, LinkState, StimulusKind
from cyborg_common.pulse import Pulse
from cyborg_common.radio_protocol import (
    Ack,
    AckResult,
    Channel,
    Frame,
    FrameDecoder,
    Heartbeat,
    StimState,
    StimulusBatch,
    StopAll,
    Telemetry,
    encode,
)

SAFE = SafetyConfig(
    max_amplitude=2.5, duty_limit=0.5, duty_window=10.0, max_duration=1.0, max_frequency=100.0
)
LINK = DriverConfig(
    ack_timeout=0.5,
    link_timeout=1.0,
    command_timeout=2.0,
    heartbeat_period=0.2,
    estop_repeat_period=0.2,
    reconnect_min=0.5,
    reconnect_max=4.0,
)


class FakeBaseStation:
    """A transport whose far end acks every frame (unless told not to) and can be unplugged."""

    def __init__(self) -> None:
        self.frames: list[Frame] = []
        self.acking = True
        self.unplugged = False
        self.opens = 0
        self.open_attempts: list[float] = []
        self.clock = 0.0
        self._decoder = FrameDecoder()
        self._out = bytearray()

    def open(self) -> None:
        self.open_attempts.append(self.clock)
        if self.unplugged:
            raise LinkError("no such device")
        self.opens += 1

    def close(self) -> None:
        pass

    def write(self, data: bytes) -> None:
        if self.unplugged:
            raise LinkError("device gone")
        for f in self._decoder.feed(data):
            self.frames.append(f)
            if self.acking:
                self._out += encode(Frame(0, Ack(f.sequence)))

    def read(self) -> bytes:
        if self.unplugged:
            raise LinkError("device gone")
        out, self._out = bytes(self._out), bytearray()
        return out

    def telemetry(self, backpack_id: int, mv: int = 3800) -> None:
        self._out += encode(Frame(0, Telemetry(backpack_id, mv, 255, 0, StimState.IDLE)))

    def commands(self):
        return [
            c for f in self.frames if isinstance(f.body, StimulusBatch) for c in f.body.commands
        ]

    def stops(self) -> int:
        return sum(isinstance(f.body, StopAll) for f in self.frames)


def req(cid=1, kind=StimulusKind.LEFT, amplitude=2.0, duration=0.5, freq=50.0) -> Pulse:
    return Pulse(cid, kind, amplitude, duration, freq)


def running(ids=range(5)) -> tuple[RadioDriver, FakeBaseStation]:
    base = FakeBaseStation()
    driver = RadioDriver(LINK, SafetyLayer(SAFE, list(ids)), base)
    driver.tick(0.0)  # opens, heartbeat
    driver.tick(0.05)  # reads the ack: link up
    assert driver.link_up
    return driver, base


# --- safety layer ------------------------------------------------------------------------------


def test_amplitude_is_clamped_and_counted():
    s = SafetyLayer(SAFE, [1])
    assert s.admit(1, 10.0, 0.5, 50, 0.0, estop=False, link_up=True) == Admitted(2.5, True)
    assert s.admit(1, 2.0, 0.5, 50, 1.0, estop=False, link_up=True) == Admitted(2.0, False)
    assert s.counters[1].clamped == 1


@pytest.mark.parametrize("limit", [2.6, 10.0, math.inf, math.nan, 0.0])
def test_max_amplitude_cannot_be_raised_above_2_5_volts(limit):
    with pytest.raises(ValueError, match=r"never raised above 2.5 V"):
        SafetyConfig(**{**SAFE.__dict__, "max_amplitude": limit})


def test_a_lowered_limit_is_honoured():
    s = SafetyLayer(SafetyConfig(**{**SAFE.__dict__, "max_amplitude": 1.5}), [1])
    assert s.admit(1, 2.5, 0.5, 50, 0.0, estop=False, link_up=True).amplitude == 1.5


@pytest.mark.parametrize(
    "kwargs, reason",
    [
        (dict(estop=True, link_up=True), Refusal.ESTOP),
        (dict(estop=False, link_up=False), Refusal.LINK_DOWN),
    ],
)
def test_estop_and_dead_link_refuse(kwargs, reason):
    s = SafetyLayer(SAFE, [1])
    assert s.admit(1, 2.0, 0.5, 50, 0.0, **kwargs) is reason
    assert s.counters[1].refused[reason] == 1 and s.counters[1].stimulated_time == 0


@pytest.mark.parametrize(
    "amplitude, duration, freq",
    [
        (math.nan, 0.5, 50),
        (2.0, 1.5, 50),
        (2.0, 0.5, 500),
        (-1.0, 0.5, 50),
        (2.0, 0.0, 50),
        (2.0, math.inf, 50),
    ],
)
def test_bad_commands_are_refused(amplitude, duration, freq):
    assert (
        SafetyLayer(SAFE, [1]).admit(1, amplitude, duration, freq, 0.0, False, True)
        is Refusal.BAD_COMMAND
    )


def test_unknown_backpack_is_refused():
    s = SafetyLayer(SAFE, [1])
    assert (
        s.admit(9, 2.0, 0.5, 50, 0.0, False, True) is Refusal.UNKNOWN_BACKPACK
        and s.unknown_refused == 1
    )


def test_duty_cycle_limit_over_a_sliding_window():
    s = SafetyLayer(SAFE, [1])  # at most 5 s of stimulation in any 10 s
    admitted = [isinstance(s.admit(1, 2.0, 1.0, 50, t, False, True), Admitted) for t in range(8)]
    assert admitted == [True] * 5 + [False] * 3
    assert s.counters[1].refused[Refusal.DUTY_CYCLE] == 3
    assert isinstance(
        s.admit(1, 2.0, 1.0, 50, 11.0, False, True), Admitted
    )  # the first pulse left the window


# --- driver ------------------------------------------------------------------------------------


def test_requests_of_one_tick_go_out_in_one_batch_frame_with_the_newest_per_backpack():
    d, base = running()
    d.submit(req(1, StimulusKind.LEFT), 0.06)
    d.submit(req(2, StimulusKind.ACCELERATE, 1.2), 0.06)
    d.submit(req(1, StimulusKind.RIGHT), 0.07)
    sent = d.tick(0.1)
    batches = [f for f in base.frames if isinstance(f.body, StimulusBatch)]
    assert len(batches) == 1
    assert {(c.backpack_id, c.channel, c.amplitude_mv) for c in batches[0].body.commands} == {
        (1, Channel.TURN_RIGHT, 2000),
        (2, Channel.CERCI, 1200),
    }
    assert [(c.pulse.cyborg_id, c.admitted.amplitude) for c in sent] == [(1, 2.0), (2, 1.2)]


def test_a_large_swarm_is_split_into_frames_of_26():
    d, base = running(range(60))
    for i in range(60):
        d.submit(req(i), 0.06)
    assert len(d.tick(0.1)) == 60
    assert [len(f.body.commands) for f in base.frames if isinstance(f.body, StimulusBatch)] == [
        26,
        26,
        8,
    ]


def test_ten_volts_leave_as_two_and_a_half():
    d, base = running()
    d.submit(req(3, amplitude=10.0), 0.06)
    (sent,) = d.tick(0.1)
    assert sent.admitted.amplitude == MAX_AMPLITUDE_V and base.commands()[0].amplitude_mv == 2500


def test_acks_and_drops_are_counted_per_backpack():
    d, base = running()
    d.submit(req(1), 0.06)
    d.tick(0.1)
    d.tick(0.15)
    assert d.backpacks[1].frames_sent == 1 and d.backpacks[1].frames_acked == 1
    base.acking = False
    d.submit(req(1), 0.2)
    d.tick(0.25)
    d.tick(0.8)  # the frame's ack is overdue
    assert d.backpacks[1].frames_dropped == 1


def test_applied_means_acknowledged_and_the_rest_is_reported_unacknowledged():
    d, base = running()
    d.submit(req(1), 0.06)
    d.submit(req(2), 0.06)
    assert len(d.send_pending(0.07)) == 2
    assert d.take_applied() == []  # sent, not yet acknowledged
    d.tick(0.1)  # reads the ack
    applied = d.take_applied()
    assert [(c.pulse.cyborg_id, c.sent, c.acked) for c in applied] == [
        (1, 0.07, 0.1),
        (2, 0.07, 0.1),
    ]
    assert d.take_applied() == [] and d.take_unacknowledged() == []  # each reported once
    # a radio outage: frames go out, no ack comes back
    base.acking = False
    d.submit(req(3), 0.2)
    d.send_pending(0.2)
    d.tick(0.3)
    assert d.take_applied() == [] and d.take_unacknowledged() == []  # not yet given up
    d.tick(0.75)  # the ack is overdue (0.5 s)
    (lost,) = d.take_unacknowledged()
    assert lost.pulse.cyborg_id == 3 and lost.acked is None and d.take_applied() == []
    assert d.backpacks[3].unacknowledged == 1 and d.backpacks[3].frames_dropped == 1


def test_a_refused_frame_is_unacknowledged():
    d, base = running()
    base.acking = False
    d.submit(req(1), 0.06)
    d.send_pending(0.06)
    (batch,) = [f for f in base.frames if isinstance(f.body, StimulusBatch)]
    base._out += encode(Frame(0, Ack(batch.sequence, result=AckResult.UNKNOWN_BACKPACK)))
    d.tick(0.1)
    assert d.take_applied() == [] and [c.pulse.cyborg_id for c in d.take_unacknowledged()] == [1]


@pytest.mark.parametrize(
    "amplitude, duration, freq", [(2.0, 0.5, 0.4), (2.0, 0.0004, 50.0), (0.0004, 0.5, 50.0)]
)
def test_a_command_that_is_zero_on_the_wire_is_refused(amplitude, duration, freq):
    d, base = running()
    d.submit(req(1, amplitude=amplitude, duration=duration, freq=freq), 0.06)
    assert d.tick(0.1) == [] and base.commands() == []
    assert d.safety.counters[1].refused[Refusal.BELOW_RESOLUTION] == 1


def test_estop_stops_at_once_refuses_everything_and_repeats_stop_all():
    d, base = running()
    d.submit(req(1), 0.06)
    d.set_estop(True, 0.07)
    assert base.stops() == 1  # immediately, not at the next tick
    assert d.take_refused() == [(req(1), Refusal.ESTOP)]  # the queued request, refused by it
    assert d.safety.counters[1].refused[Refusal.ESTOP] == 1
    assert d.tick(0.1) == [] and d.take_refused() == []  # refused once, not sent later
    d.submit(req(2), 0.11)
    assert d.tick(0.15) == [] and d.safety.counters[2].refused[Refusal.ESTOP] == 1
    assert d.take_refused() == [(req(2), Refusal.ESTOP)]
    for t in (0.3, 0.5, 0.7):
        d.tick(t)
    assert base.stops() >= 3 and not base.commands()
    d.set_estop(False, 0.8)
    d.submit(req(2), 0.81)
    assert len(d.tick(0.85)) == 1


def test_watchdog_sends_stop_all_when_commands_stop():
    d, base = running()
    d.submit(req(1), 0.06)
    d.tick(0.1)
    d.tick(2.0)
    assert base.stops() == 0
    d.tick(2.2)
    assert base.stops() == 1 and d.stops_sent[StopReason.WATCHDOG_COMMANDS] == 1
    d.tick(5.0)
    assert base.stops() == 1  # once per silence


def test_no_acks_means_link_down_stop_all_and_refusals_not_queued():
    d, base = running()
    base.acking = False
    t = 0.1
    while d.link_up and t < 3:
        d.tick(t)
        t += 0.05
    assert not d.link_up and 1.0 <= t <= 1.3
    assert d.stops_sent[StopReason.WATCHDOG_ACKS] == 1
    d.submit(req(1), t)
    assert d.tick(t + 0.05) == [] and d.safety.counters[1].refused[Refusal.LINK_DOWN] == 1
    assert d.take_refused() == [(req(1), Refusal.LINK_DOWN)]
    base.acking = True
    d.tick(t + 0.3)  # heartbeat acked
    d.tick(t + 0.35)
    assert d.link_up
    assert d.tick(t + 0.4) == []  # the refused request did not come back late


def test_unplugged_device_is_reopened_with_back_off_and_resumes():
    d, base = running()
    base.unplugged = True
    d.submit(req(1), 0.1)
    d.tick(0.1)
    assert not d.open and not d.link_up
    t = 0.15
    while not d.open and t < 10:
        base.clock = t
        base.unplugged = t < 5.0  # plugged back in at t = 5 s
        d.tick(t)
        t = round(t + 0.05, 2)
    attempts = base.open_attempts[1:]  # the first was the start-up open
    gaps = [round(b - a, 2) for a, b in itertools.pairwise(attempts)]
    assert gaps == pytest.approx(
        [1.0, 2.0, 4.0], abs=0.051
    )  # 0.5 s at the loss, then doubling to the 4 s cap
    assert d.open and base.opens == 2
    d.tick(t + 0.05)
    assert d.link_up
    d.submit(req(1), t + 0.06)
    assert len(d.tick(t + 0.1)) == 1


def test_backpack_link_state_follows_telemetry():
    d, base = running()
    assert d.link_state(1, 0.1) is LinkState.UNKNOWN
    base.telemetry(1, mv=3650)
    d.tick(0.1)
    assert d.link_state(1, 0.1) is LinkState.UP and d.backpacks[1].battery_mv == 3650
    d.tick(3.0)
    assert d.link_state(1, 3.2) is LinkState.DOWN


def test_shutdown_sends_stop_all_and_closes():
    d, base = running()
    d.shutdown(1.0)
    assert base.stops() == 3 and not d.open


def test_heartbeats_keep_the_link_alive_without_commands():
    d, base = running()
    for k in range(40):
        d.tick(0.1 + 0.05 * k)
    assert d.link_up and sum(isinstance(f.body, Heartbeat) for f in base.frames) >= 9
