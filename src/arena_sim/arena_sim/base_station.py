"""The simulated radio base station: what a real one does with the frames backpack_radio sends.

:class:`BaseStation` is the station itself, transport-free: it decodes exactly the frames of
cyborg_common.radio_protocol, acks every frame, reports each backpack's telemetry (battery, link
quality, last sequence, stimulation state) every ``telemetry_period``, and hands the decoded
pulses to the arena, the only way stimuli reach the simulated insects. Addressing: a unicast
STOP_ALL stops one backpack; simulated backpack i belongs to group bit i % 32.

:class:`UdpBaseStation` serves it on UDP loopback, for the node; the headless batch connects the
radio driver to the same station in memory (``swarm_experiment.headless``).
"""

from __future__ import annotations

import contextlib
import ipaddress
import math
import socket
from collections.abc import Hashable
from dataclasses import dataclass
from typing import ClassVar

from cyborg_common.parameter import NON_NEGATIVE, POSITIVE, check_fields, param
from cyborg_common.radio_protocol import (
    Ack,
    AckResult,
    AddressMode,
    Frame,
    FrameDecoder,
    StimState,
    Stimulus,
    StimulusBatch,
    StimulusCommand,
    StopAll,
    Telemetry,
    encode,
)

__all__ = ["BaseStation", "BaseStationParams", "StopCommand", "UdpBaseStation"]

_STATE_OF_CHANNEL = (StimState.TURN_LEFT, StimState.TURN_RIGHT, StimState.CERCI)
TELEMETRY_PER_DATAGRAM = 8  # telemetry frames batched in one datagram, as a real station does


@dataclass(frozen=True)
class StopCommand:
    """A STOP_ALL frame's effect: pending pulses cut for these backpacks."""

    backpack_ids: list[int] | None  # None: every backpack


@dataclass(frozen=True)
class BaseStationParams:
    """The simulated base station's telemetry and battery model."""

    SECTION: ClassVar[str] = "base_station."

    telemetry_period: float = param("s between a backpack's telemetry frames", POSITIVE)
    battery_start: float = param("V of a charged backpack", POSITIVE)
    battery_drain_per_pulse: float = param("V per pulse train", NON_NEGATIVE)
    battery_drain_per_second: float = param("V per s", NON_NEGATIVE)

    def __post_init__(self) -> None:
        check_fields(self)


Command = StimulusCommand | StopCommand


class BaseStation:
    """The station itself, transport-free: frames in, commands, acks and telemetry out."""

    def __init__(self, n_backpacks: int, params: BaseStationParams):
        self.n = n_backpacks
        self.params = params
        self._decoders: dict[Hashable, FrameDecoder] = {}
        self._sequence = 0
        self.last_sequence = 0
        self.pulses = [0] * n_backpacks
        self.stim_until = [-math.inf] * n_backpacks
        self.stim_state = [StimState.IDLE] * n_backpacks
        self._next_telemetry = 0.0
        self.frames_received = 0

    def receive(
        self, data: bytes, now: float, source: Hashable = None
    ) -> tuple[list[Command], list[bytes]]:
        """Bytes from one sender at ``now`` (sim s): the commands to apply and the replies
        (acks)."""
        commands: list[Command] = []
        replies: list[bytes] = []
        for frame in self._decoders.setdefault(source, FrameDecoder()).feed(data):
            self.frames_received += 1
            self.last_sequence = frame.sequence
            done, result = self._handle(frame, now)
            commands += done
            replies.append(encode(self._frame(Ack(frame.sequence, result=result))))
        return commands, replies

    def telemetry(self, now: float) -> list[bytes]:
        """The telemetry datagrams due at ``now``: every backpack's, when a period has passed."""
        if now < self._next_telemetry:
            return []
        self._next_telemetry = now + self.params.telemetry_period
        frames = []
        for i in range(self.n):
            state = self.stim_state[i] if now < self.stim_until[i] else StimState.IDLE
            frames.append(
                encode(
                    self._frame(
                        Telemetry(
                            i,
                            max(0, round(self.battery(i, now) * 1000)),
                            230,
                            self.last_sequence,
                            state,
                        )
                    )
                )
            )
        return [
            b"".join(frames[k : k + TELEMETRY_PER_DATAGRAM])
            for k in range(0, len(frames), TELEMETRY_PER_DATAGRAM)
        ]

    def battery(self, i: int, now: float) -> float:
        """V, a LiPo draining with time and pulses."""
        p = self.params
        return (
            p.battery_start
            - p.battery_drain_per_pulse * self.pulses[i]
            - p.battery_drain_per_second * now
        )

    def _handle(self, frame: Frame, now: float) -> tuple[list[Command], AckResult]:
        body = frame.body
        out: list[Command] = []
        result = AckResult.OK
        if isinstance(body, (Stimulus, StimulusBatch)):
            for c in [body.command] if isinstance(body, Stimulus) else list(body.commands):
                if not 0 <= c.backpack_id < self.n:
                    result = AckResult.UNKNOWN_BACKPACK
                    continue
                self.pulses[c.backpack_id] += 1
                self.stim_until[c.backpack_id] = now + c.duration_ms / 1000
                self.stim_state[c.backpack_id] = _STATE_OF_CHANNEL[c.channel]
                out.append(c)
        elif isinstance(body, StopAll):
            out.append(StopCommand(self._addressed(frame)))
            for i in self._addressed(frame) or range(self.n):
                self.stim_until[i] = now
        return out, result

    def _addressed(self, frame: Frame) -> list[int] | None:
        if frame.address_mode == AddressMode.UNICAST:
            return [frame.address] if 0 <= frame.address < self.n else []
        if frame.address_mode == AddressMode.GROUP:
            return [i for i in range(self.n) if frame.address >> (i % 32) & 1]
        return None

    def _frame(self, body) -> Frame:
        self._sequence = (self._sequence + 1) & 0xFFFF
        return Frame(self._sequence, body)


class UdpBaseStation:
    """A :class:`BaseStation` on a UDP loopback socket that serves one radio driver, at
    ``(host, driver_port)``: datagrams from any other address are dropped and counted, and acks
    and telemetry go to the driver only.

    The bind is exclusive (no SO_REUSEADDR): a second process cannot share the port and take the
    frames; a port in use is an OSError naming it.
    """

    def __init__(self, host: str, port: int, station: BaseStation, driver_port: int):
        address = socket.gethostbyname(host)
        if not ipaddress.ip_address(address).is_loopback:
            raise ValueError(f"the simulated base station listens on loopback only, not {host}")
        self.station = station
        self.driver = (address, driver_port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind((host, port))
        except OSError as exc:
            self.sock.close()
            raise OSError(
                f"the base station cannot bind UDP {host}:{port}: {exc.strerror}"
            ) from exc
        self.sock.setblocking(False)
        self.port = self.sock.getsockname()[1]
        self.foreign_dropped = 0

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()

    def poll(self, now: float) -> list[Command]:
        """Read every pending datagram, ack each frame, and return the commands to apply now (sim
        s)."""
        commands: list[Command] = []
        while True:
            try:
                data, source = self.sock.recvfrom(65535)
            except (BlockingIOError, ConnectionRefusedError):
                break
            if source != self.driver:
                self.foreign_dropped += 1
                continue
            done, replies = self.station.receive(data, now, source)
            commands += done
            for reply in replies:
                self._send(reply)
        for datagram in self.station.telemetry(now):
            self._send(datagram)
        return commands

    def _send(self, data: bytes) -> None:
        with contextlib.suppress(OSError):  # the driver went away: it sees missing acks then
            self.sock.sendto(data, self.driver)
