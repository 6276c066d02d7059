"""The radio driver's logic, transport-agnostic and clock-agnostic (time is passed in, s).

Pulses are sent as they come (:meth:`RadioDriver.send_pending`, which the node calls once the
pulses that arrived together are in) and at the latest on the next tick. Each control tick
(:meth:`RadioDriver.tick`) the driver:

1. reads what the base station sent (acks, telemetry) and updates the link;
2. reconnects a closed transport, with exponential back-off;
3. sends one STIMULUS_BATCH frame (split at the protocol's 26 commands) with the newest pulse
   per backpack since the last tick, each admitted by the safety layer; pulses made while the
   link is down or the e-stop is set are refused, never kept for later;
4. sends a heartbeat when nothing else was sent for ``heartbeat_period``, so the link is known
   alive between commands (the base station acks every frame);
5. sends STOP_ALL when the e-stop is set (repeated every ``estop_repeat_period``), when no
   pulse came for ``command_timeout`` (once per silence), and when the link is lost (no ack
   for ``link_timeout``).

Frames not acked within ``ack_timeout`` count as dropped for the backpacks they addressed.
A pulse is *applied* only when the base station acks its frame (:meth:`RadioDriver.take_applied`,
with the ack's time); one whose frame is refused or never acked is *unacknowledged*
(:meth:`RadioDriver.take_unacknowledged`), so what is reported applied really arrived.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import ClassVar, Protocol

from cyborg_common.config import Defaults
from cyborg_common.contract import LinkState, StimulusKind
from cyborg_common.parameter import POSITIVE, check_fields, from_values, param
from cyborg_common.pulse import Pulse
from cyborg_common.radio_protocol import (
    BROADCAST_ADDRESS,
    Ack,
    AckResult,
    AddressMode,
    Channel,
    Frame,
    FrameDecoder,
    Heartbeat,
    StimulusBatch,
    StimulusCommand,
    StopAll,
    Telemetry,
    encode,
    wire_units,
)

from .safety import Admitted, Refusal, SafetyConfig, SafetyLayer

DEFAULTS = Defaults("backpack_radio.yaml", "backpack_radio")
# what the node logs when the base station answers (launchers wait for it: no run without its
# radio) and before a transport error
LINK_UP_LOG, TRANSPORT_ERROR_LOG = "radio link up", "radio transport:"


class LinkError(OSError):
    """The transport cannot be used: device unplugged, socket error, port missing."""


class Transport(Protocol):
    """How frames reach the base station (serial, UDP, in memory, or nowhere)."""

    def open(self) -> None:
        """Open the link; LinkError if it cannot be opened."""

    def close(self) -> None:
        """Close the link."""

    def write(self, data: bytes) -> None:
        """Send bytes; LinkError if the link broke."""

    def read(self) -> bytes:
        """What arrived since the last call, b"" if nothing; never blocks."""


CHANNEL_OF = {
    StimulusKind.LEFT: Channel.TURN_LEFT,
    StimulusKind.RIGHT: Channel.TURN_RIGHT,
    StimulusKind.ACCELERATE: Channel.CERCI,
}
"""The backpack channel that carries each kind of stimulus."""


@dataclass(frozen=True)
class DriverConfig:
    """The link's timeouts and periods."""

    SECTION: ClassVar[str] = "link."

    ack_timeout: float = param("s, a frame not acked by then counts as dropped", POSITIVE)
    link_timeout: float = param("s without any ack: link down, stop-all", POSITIVE)
    command_timeout: float = param("s without a stimulus request: stop-all (once)", POSITIVE)
    heartbeat_period: float = param("s, heartbeat when nothing else was sent", POSITIVE)
    estop_repeat_period: float = param(
        "s between repeated stop-all frames while the e-stop is set", POSITIVE
    )
    reconnect_min: float = param("s, first reconnect back-off", POSITIVE)
    reconnect_max: float = param("s, longest reconnect back-off (>= link.reconnect_min)", POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.reconnect_min > self.reconnect_max:
            raise ValueError("link.reconnect_min must not exceed link.reconnect_max")


class StopReason(StrEnum):
    """Why a STOP_ALL was sent."""

    ESTOP = "estop"
    WATCHDOG_COMMANDS = "no_commands"
    WATCHDOG_ACKS = "no_acks"
    SHUTDOWN = "shutdown"


@dataclass(frozen=True)
class Sent:
    """A pulse in a frame that went out: what the safety layer admitted, and when (s)."""

    pulse: Pulse
    admitted: Admitted
    sent: float  # s, driver clock
    acked: float | None = None  # s, when the base station acked its frame; None: it never did


@dataclass
class BackpackLink:
    """What the driver knows of one backpack's link."""

    frames_sent: int = 0
    frames_acked: int = 0
    frames_dropped: int = 0
    unacknowledged: int = 0  # pulses sent whose frame was refused or never acked
    battery_mv: int | None = None
    link_quality: float = 0.0  # 0..1
    last_telemetry: float = -math.inf


class RadioDriver:
    """The radio's logic: pulses in, frames out through the safety layer, link and watchdogs
    kept."""

    def __init__(
        self,
        config: DriverConfig,
        safety: SafetyLayer,
        transport: Transport,
        telemetry_timeout: float = 3.0,
    ):
        self.config = config
        self.safety = safety
        self.transport = transport
        self.telemetry_timeout = telemetry_timeout
        self.decoder = FrameDecoder()
        self.backpacks = {i: BackpackLink() for i in safety.counters}
        self.estop = False
        self.open = False
        self.link_up = False
        self.stops_sent: dict[StopReason, int] = {r: 0 for r in StopReason}
        self.link_losses = 0
        self._sequence = 0
        self._pending: dict[int, Pulse] = {}
        # seq -> (sent s, the pulses it carries: none for a stop-all or a heartbeat)
        self._awaiting: dict[int, tuple[float, list[Sent]]] = {}
        self._applied: list[Sent] = []
        self._unacknowledged: list[Sent] = []
        self._refused: list[tuple[Pulse, Refusal]] = []
        self.last_error: str | None = None  # the transport's last error (cleared when it opens)
        self._last_ack = -math.inf
        self._last_sent = -math.inf
        self._last_pulse = -math.inf
        self._watchdog_fired = True  # nothing to stop before the first pulse
        self._last_estop_stop = -math.inf
        self._next_reconnect = -math.inf
        self._backoff = config.reconnect_min

    # --- inputs ---------------------------------------------------------------------------------

    def submit(self, pulse: Pulse, now: float) -> None:
        """Queue for the next tick; a newer pulse for the same backpack replaces an older one."""
        self._pending[pulse.cyborg_id] = pulse
        self._last_pulse = now
        self._watchdog_fired = False

    def set_estop(self, on: bool, now: float) -> None:
        """Set or clear the e-stop; setting it refuses what is queued and sends STOP_ALL at
        once."""
        self.estop = on
        if on:
            self._flush(now)  # each queued pulse refused by the e-stop, and counted
            self._send_stop(StopReason.ESTOP, now)
            self._last_estop_stop = now

    # --- the tick -------------------------------------------------------------------------------

    def send_pending(self, now: float) -> list[Sent]:
        """Send what was submitted since the last send now, without waiting for a tick (the
        link's state brought up to date first); returns what was really sent."""
        self.poll(now)
        self._check_link(now)
        return self._flush(now)

    def take_applied(self) -> list[Sent]:
        """The pulses whose frames the base station acked since the last call, in ack order."""
        out, self._applied = self._applied, []
        return out

    def take_refused(self) -> list[tuple[Pulse, Refusal]]:
        """The pulses refused before sending since the last call (e-stop, safety limits, link
        down), each with why."""
        out, self._refused = self._refused, []
        return out

    def take_unacknowledged(self) -> list[Sent]:
        """The pulses sent since the last call whose frames were refused or not acked in time."""
        out, self._unacknowledged = self._unacknowledged, []
        return out

    def tick(self, now: float) -> list[Sent]:
        """One control tick; returns what was really sent."""
        self.poll(now)
        if not self.open and now >= self._next_reconnect:
            self._reconnect(now)
        self._expire_acks(now)
        self._check_link(now)
        applied = self._flush(now)
        if self.estop and now - self._last_estop_stop >= self.config.estop_repeat_period:
            self._send_stop(StopReason.ESTOP, now)
            self._last_estop_stop = now
        if not self._watchdog_fired and now - self._last_pulse > self.config.command_timeout:
            self._watchdog_fired = True
            self._send_stop(StopReason.WATCHDOG_COMMANDS, now)
        if self.open and now - self._last_sent >= self.config.heartbeat_period:
            self._send(Heartbeat(int(now * 1000) & 0xFFFFFFFF), now)
        return applied

    def poll(self, now: float) -> None:
        """Read what the base station sent (acks, telemetry) and update the link."""
        if not self.open:
            return
        try:
            data = self.transport.read()
        except LinkError as exc:
            self._lose_transport(now, exc)
            return
        for frame in self.decoder.feed(data):
            self._receive(frame, now)

    def shutdown(self, now: float, repeats: int = 3) -> None:
        """Stop-all a few times (the link is lossy), then close."""
        self._pending.clear()
        for _ in range(repeats):
            self._send_stop(StopReason.SHUTDOWN, now)
        if self.open:
            self.transport.close()
            self.open = False
        self.link_up = False

    # --- status ---------------------------------------------------------------------------------

    def link_state(self, backpack_id: int, now: float) -> LinkState:
        """DOWN: transport closed or acks stopped; UNKNOWN: nothing heard yet; UP: acked and the
        backpack's telemetry is recent.
        """
        if not self.open or (not self.link_up and self._last_ack > -math.inf):
            return LinkState.DOWN
        last = self.backpacks[backpack_id].last_telemetry
        if not self.link_up or last == -math.inf:
            return LinkState.UNKNOWN
        return LinkState.UP if now - last <= self.telemetry_timeout else LinkState.DOWN

    # --- internals ------------------------------------------------------------------------------

    def _check_link(self, now: float) -> None:
        if self.link_up and now - self._last_ack > self.config.link_timeout:
            self.link_up = False
            self.link_losses += 1
            self._send_stop(StopReason.WATCHDOG_ACKS, now)

    def _flush(self, now: float) -> list[Sent]:
        pulses, self._pending = list(self._pending.values()), {}
        admitted: list[tuple[Pulse, Admitted]] = []
        for r in pulses:
            decision = self.safety.admit(
                r.cyborg_id,
                r.amplitude,
                r.duration,
                r.pulse_frequency,
                now,
                estop=self.estop,
                link_up=self.link_up and self.open,
            )
            if isinstance(decision, Admitted):
                admitted.append((r, decision))
            else:
                self._refused.append((r, decision))
        sent: list[Sent] = []
        for k in range(0, len(admitted), StimulusBatch.MAX_COMMANDS):
            chunk = [Sent(r, a, now) for r, a in admitted[k : k + StimulusBatch.MAX_COMMANDS]]
            commands = tuple(
                StimulusCommand(
                    c.pulse.cyborg_id,
                    CHANNEL_OF[c.pulse.kind],
                    *wire_units(c.admitted.amplitude, c.pulse.duration, c.pulse.pulse_frequency),
                )
                for c in chunk
            )
            if self._send(StimulusBatch(commands), now, chunk):
                sent += chunk
        return sent

    def _send_stop(self, reason: StopReason, now: float) -> None:
        if self._send(StopAll(), now):
            self.stops_sent[reason] += 1

    def _send(self, body, now: float, pulses: list[Sent] | None = None) -> bool:
        if not self.open:
            return False
        seq = self._sequence
        self._sequence = (self._sequence + 1) & 0xFFFF
        try:
            self.transport.write(encode(Frame(seq, body, AddressMode.BROADCAST, BROADCAST_ADDRESS)))
        except LinkError as exc:
            self._lose_transport(now, exc)
            return False
        self._last_sent = now
        lost = self._awaiting.pop(seq, None)  # 65536 frames ago: long expired on any real link
        if lost is not None:
            self._unacknowledge(lost)
        self._awaiting[seq] = (now, pulses or [])
        for c in pulses or []:
            self.backpacks[c.pulse.cyborg_id].frames_sent += 1
        return True

    def _receive(self, frame: Frame, now: float) -> None:
        body = frame.body
        if isinstance(body, Ack):
            self._last_ack = now
            self.link_up = True
            self._backoff = self.config.reconnect_min
            sent = self._awaiting.pop(body.acked_sequence, None)
            if sent is None:
                return
            if body.result is not AckResult.OK:
                self._unacknowledge(sent)
                return
            for c in sent[1]:
                self.backpacks[c.pulse.cyborg_id].frames_acked += 1
            self._applied += [replace(c, acked=now) for c in sent[1]]
        elif isinstance(body, Telemetry) and body.backpack_id in self.backpacks:
            link = self.backpacks[body.backpack_id]
            link.battery_mv, link.link_quality, link.last_telemetry = (
                body.battery_mv,
                body.link_quality / 255,
                now,
            )

    def _expire_acks(self, now: float) -> None:
        timeout = self.config.ack_timeout
        for seq in [s for s, (t, *_) in self._awaiting.items() if now - t > timeout]:
            self._unacknowledge(self._awaiting.pop(seq))

    def _unacknowledge(self, sent: tuple[float, list[Sent]]) -> None:
        for c in sent[1]:
            link = self.backpacks[c.pulse.cyborg_id]
            link.frames_dropped += 1
            link.unacknowledged += 1
        self._unacknowledged += sent[1]

    def _reconnect(self, now: float) -> None:
        try:
            self.transport.open()
        except LinkError as exc:
            self.last_error = str(exc)
            self._next_reconnect = now + self._backoff
            self._backoff = min(self._backoff * 2, self.config.reconnect_max)
            return
        self.last_error = None
        self.open = True
        self._send(Heartbeat(int(now * 1000) & 0xFFFFFFFF), now)

    def _lose_transport(self, now: float, error: LinkError) -> None:
        self.last_error = str(error)
        if self.open:
            with contextlib.suppress(LinkError):
                self.transport.close()
        if self.link_up:
            self.link_losses += 1
        self.open = False
        self.link_up = False
        self._pending.clear()
        self._next_reconnect = now + self._backoff
        self._backoff = min(self._backoff * 2, self.config.reconnect_max)


def driver_from_values(values: dict, backpack_ids: list[int], transport: Transport) -> RadioDriver:
    """The driver and its safety layer from the node's parameter values (``safety.*``, ``link.*``);
    ValueError names a bad one.
    """
    safety = SafetyLayer(from_values(SafetyConfig, values), backpack_ids)
    return RadioDriver(
        from_values(DriverConfig, values),
        safety,
        transport,
        telemetry_timeout=values["link.telemetry_timeout"],
    )
