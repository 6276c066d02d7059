"""The backpack radio wire protocol: frame layout, message payloads, encoder and stream decoder.

Pure Python (no rclpy); shared by backpack_radio's driver and arena_sim's simulated base
station. The byte layouts are specified in backpack_radio's README so that firmware can
implement them.

Frame (all integers little-endian)::

    offset  size  field
    0       2     start marker 0xA5 0x5A
    2       2     length L = bytes from `version` to the end of the payload (9 + payload size)
    4       1     version (PROTOCOL_VERSION)
    5       1     message type (MsgType)
    6       2     sequence number (wraps at 65536)
    8       1     address mode (AddressMode)
    9       4     address: backpack id (UNICAST), group bit mask (GROUP), 0xFFFFFFFF (BROADCAST)
    13      L-9   payload
    4+L     2     CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) over bytes 4 .. 4+L-1

A decoder that loses a byte resynchronises: it looks for the next start marker, and a frame is
only accepted if its length is sane and its CRC matches, otherwise the search resumes one byte
after the false marker.
"""

from __future__ import annotations

import binascii
import struct
from collections import Counter
from dataclasses import dataclass, field
from enum import IntEnum

from cyborg_common.contract import Channel  # the channel byte's values, defined with the contract

START = b"\xa5\x5a"
PROTOCOL_VERSION = 1
HEADER = struct.Struct("<BBHBI")  # version, type, sequence, address mode, address
MAX_FRAME_BYTES = 255  # fits one packet of common 2.4 GHz radios (e.g. ESP-NOW's 250 is near)
MAX_LENGTH = MAX_FRAME_BYTES - 6  # L: the frame less marker, length and CRC
BROADCAST_ADDRESS = 0xFFFFFFFF
BASE_STATION_ID = 0xFFFF  # sender id of frames from the base station itself


class MsgType(IntEnum):
    """A frame's body type."""

    STIMULUS = 0x01
    STIMULUS_BATCH = 0x02
    STOP_ALL = 0x03
    ACK = 0x04
    TELEMETRY = 0x05
    HEARTBEAT = 0x06


class AddressMode(IntEnum):
    """Who a frame addresses: every backpack, one, or a group (bit mask)."""

    UNICAST = 0
    GROUP = 1
    BROADCAST = 2


class StimState(IntEnum):
    """What a backpack reports it is stimulating."""

    IDLE = 0
    TURN_LEFT = 1  # Channel.TURN_LEFT: the right antenna's electrodes
    TURN_RIGHT = 2  # Channel.TURN_RIGHT: the left antenna's electrodes
    CERCI = 3


class AckResult(IntEnum):
    """The base station's verdict on a frame."""

    OK = 0
    REFUSED = 1  # e.g. the backpack's own amplitude limit
    UNKNOWN_BACKPACK = 2


@dataclass(frozen=True)
class StimulusCommand:
    """One pulse train for one backpack: payload of STIMULUS, element of STIMULUS_BATCH."""

    backpack_id: int
    channel: Channel
    amplitude_mv: int  # mV
    duration_ms: int  # ms
    frequency_hz: int  # Hz, pulse frequency

    FORMAT = struct.Struct("<HBHHH")  # 9 bytes

    def pack(self) -> bytes:
        """The command's bytes on the wire."""
        return self.FORMAT.pack(
            self.backpack_id, self.channel, self.amplitude_mv, self.duration_ms, self.frequency_hz
        )

    @classmethod
    def unpack(cls, data: bytes) -> StimulusCommand:
        """The command its wire bytes describe."""
        b, c, a, d, f = cls.FORMAT.unpack(data)
        return cls(b, Channel(c), a, d, f)


def wire_units(amplitude: float, duration: float, frequency: float) -> tuple[int, int, int]:
    """A pulse train's amplitude (V), duration (s) and frequency (Hz) as a StimulusCommand
    carries them: whole mV, ms and Hz."""
    return round(amplitude * 1000), round(duration * 1000), round(frequency)


@dataclass(frozen=True)
class Stimulus:
    """One pulse train for one backpack."""

    command: StimulusCommand


@dataclass(frozen=True)
class StimulusBatch:
    """Commands for many backpacks in one frame: one radio packet per control tick."""

    commands: tuple[StimulusCommand, ...]
    MAX_COMMANDS = (MAX_LENGTH - HEADER.size - 1) // StimulusCommand.FORMAT.size  # 26


@dataclass(frozen=True)
class StopAll:
    """Stop stimulating (the addressed backpacks, or all)."""

    pass


@dataclass(frozen=True)
class Ack:
    """The base station's answer to one frame."""

    acked_sequence: int
    sender_id: int = BASE_STATION_ID
    result: AckResult = AckResult.OK
    FORMAT = struct.Struct("<HHB")


@dataclass(frozen=True)
class Telemetry:
    """One backpack's battery, link quality, last sequence and stimulation state."""

    backpack_id: int
    battery_mv: int
    link_quality: int  # 0..255, 255 best
    last_sequence: int  # last sequence number the backpack saw
    stim_state: StimState
    FORMAT = struct.Struct("<HHBHB")


@dataclass(frozen=True)
class Heartbeat:
    """Keeps the link known alive between commands."""

    uptime_ms: int
    FORMAT = struct.Struct("<I")


Body = Stimulus | StimulusBatch | StopAll | Ack | Telemetry | Heartbeat


@dataclass(frozen=True)
class Frame:
    """One frame: sequence, body and addressing."""

    sequence: int
    body: Body
    address_mode: AddressMode = AddressMode.BROADCAST
    address: int = BROADCAST_ADDRESS


class ProtocolError(ValueError):
    """A frame that cannot be encoded (values out of range, too many commands)."""


def _payload(body: Body) -> tuple[MsgType, bytes]:
    if isinstance(body, Stimulus):
        return MsgType.STIMULUS, body.command.pack()
    if isinstance(body, StimulusBatch):
        if len(body.commands) > StimulusBatch.MAX_COMMANDS:
            raise ProtocolError(
                f"a batch holds at most {StimulusBatch.MAX_COMMANDS} commands, got "
                f"{len(body.commands)}"
            )
        return MsgType.STIMULUS_BATCH, bytes([len(body.commands)]) + b"".join(
            c.pack() for c in body.commands
        )
    if isinstance(body, StopAll):
        return MsgType.STOP_ALL, b""
    if isinstance(body, Ack):
        return MsgType.ACK, Ack.FORMAT.pack(body.acked_sequence, body.sender_id, body.result)
    if isinstance(body, Telemetry):
        return MsgType.TELEMETRY, Telemetry.FORMAT.pack(
            body.backpack_id,
            body.battery_mv,
            body.link_quality,
            body.last_sequence,
            body.stim_state,
        )
    if isinstance(body, Heartbeat):
        return MsgType.HEARTBEAT, Heartbeat.FORMAT.pack(body.uptime_ms)
    raise ProtocolError(f"not a message body: {body!r}")


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor."""
    return binascii.crc_hqx(data, 0xFFFF)


def encode(frame: Frame) -> bytes:
    """A frame's bytes on the wire: sync, header, body and CRC."""
    try:
        kind, payload = _payload(frame.body)
        inner = (
            HEADER.pack(
                PROTOCOL_VERSION, kind, frame.sequence & 0xFFFF, frame.address_mode, frame.address
            )
            + payload
        )
    except struct.error as exc:
        raise ProtocolError(f"value out of range in {frame!r}: {exc}") from None
    if len(inner) > MAX_LENGTH:
        raise ProtocolError(f"frame of {len(inner) + 6} bytes exceeds {MAX_FRAME_BYTES}")
    return START + struct.pack("<H", len(inner)) + inner + struct.pack("<H", crc16(inner))


def _body(kind: int, payload: bytes) -> Body:
    """Raises ValueError or struct.error on a payload that does not fit its type."""
    if kind == MsgType.STIMULUS:
        return Stimulus(StimulusCommand.unpack(payload))
    if kind == MsgType.STIMULUS_BATCH:
        n, size = payload[0], StimulusCommand.FORMAT.size
        if len(payload) != 1 + n * size:
            raise ValueError("batch length does not match its count")
        return StimulusBatch(
            tuple(
                StimulusCommand.unpack(payload[1 + k * size : 1 + (k + 1) * size]) for k in range(n)
            )
        )
    if kind == MsgType.STOP_ALL:
        if payload:
            raise ValueError("stop-all carries no payload")
        return StopAll()
    if kind == MsgType.ACK:
        seq, sender, result = Ack.FORMAT.unpack(payload)
        return Ack(seq, sender, AckResult(result))
    if kind == MsgType.TELEMETRY:
        b, mv, q, seq, state = Telemetry.FORMAT.unpack(payload)
        return Telemetry(b, mv, q, seq, StimState(state))
    if kind == MsgType.HEARTBEAT:
        return Heartbeat(*Heartbeat.FORMAT.unpack(payload))
    raise ValueError(f"unknown message type {kind}")


@dataclass
class FrameDecoder:
    """Stream decoder: feed it bytes as they come (serial) or datagrams (UDP); it never raises
    on bad input, it counts it.
    """

    buffer: bytearray = field(default_factory=bytearray)
    errors: Counter = field(
        default_factory=Counter
    )  # garbage_bytes, bad_length, bad_crc, bad_version, bad_payload

    def feed(self, data: bytes) -> list[Frame]:
        """The complete frames in the bytes received so far; damage is skipped and counted."""
        self.buffer += data
        frames: list[Frame] = []
        while True:
            start = self.buffer.find(START)
            if start < 0:
                # keep a trailing 0xA5: it may be the first half of a marker
                drop = len(self.buffer) - (1 if self.buffer[-1:] == START[:1] else 0)
                if drop:
                    self.errors["garbage_bytes"] += drop
                    del self.buffer[:drop]
                return frames
            if start:
                self.errors["garbage_bytes"] += start
                del self.buffer[:start]
            if len(self.buffer) < 4:
                return frames
            (length,) = struct.unpack_from("<H", self.buffer, 2)
            if not HEADER.size <= length <= MAX_LENGTH:
                self.errors["bad_length"] += 1
                del self.buffer[:1]  # a false marker: search again past it
                continue
            if len(self.buffer) < 4 + length + 2:
                return frames  # wait for the rest
            inner = bytes(self.buffer[4 : 4 + length])
            (crc,) = struct.unpack_from("<H", self.buffer, 4 + length)
            if crc != crc16(inner):
                self.errors["bad_crc"] += 1
                del self.buffer[:1]
                continue
            del self.buffer[: 4 + length + 2]
            version, kind, seq, mode, address = HEADER.unpack_from(inner)
            if version != PROTOCOL_VERSION:
                self.errors["bad_version"] += 1
                continue
            try:
                frames.append(
                    Frame(seq, _body(kind, inner[HEADER.size :]), AddressMode(mode), address)
                )
            except (ValueError, struct.error, IndexError):
                self.errors["bad_payload"] += 1
