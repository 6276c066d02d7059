"""The backpack wire protocol: round trips, and a decoder that survives any input."""

from __future__ import annotations

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cyborg_common.radio_protocol import (
    BASE_STATION_ID,
    MAX_FRAME_BYTES,
    PROTOCOL_VERSION,
    Ack,
    AckResult,
    AddressMode,
    Channel,
    Frame,
    FrameDecoder,
    Heartbeat,
    ProtocolError,
    StimState,
    Stimulus,
    StimulusBatch,
    StimulusCommand,
    StopAll,
    Telemetry,
    crc16,
    encode,
)

CMD = StimulusCommand(7, Channel.TURN_RIGHT, 2500, 500, 50)
FRAMES = [
    Frame(1, Stimulus(CMD), AddressMode.UNICAST, 7),
    Frame(2, StimulusBatch((CMD, StimulusCommand(3, Channel.CERCI, 1200, 250, 60)))),
    Frame(
        3,
        StimulusBatch(
            tuple(StimulusCommand(i, Channel.TURN_LEFT, 2000, 500, 50) for i in range(26))
        ),
    ),
    Frame(4, StopAll()),
    Frame(5, StopAll(), AddressMode.GROUP, 0b1010),
    Frame(65535, Ack(65534, BASE_STATION_ID, AckResult.OK)),
    Frame(6, Ack(9, 4, AckResult.REFUSED), AddressMode.UNICAST, 0),
    Frame(7, Telemetry(12, 3790, 200, 65000, StimState.CERCI)),
    Frame(8, Heartbeat(123456789)),
]


def test_crc_is_ccitt_false():
    assert crc16(b"123456789") == 0x29B1  # the standard check value of CRC-16/CCITT-FALSE


@pytest.mark.parametrize("frame", FRAMES, ids=lambda f: type(f.body).__name__)
def test_every_message_type_round_trips(frame):
    data = encode(frame)
    assert data[:2] == b"\xa5\x5a" and len(data) <= MAX_FRAME_BYTES
    decoder = FrameDecoder()
    assert decoder.feed(data) == [frame]
    assert not decoder.errors and not decoder.buffer


def test_stimulus_layout_is_as_documented():
    data = encode(Frame(0x0102, Stimulus(CMD), AddressMode.UNICAST, 7))
    assert (
        data.hex(" ")
        == (
            # marker, L=18, v1, type 1, seq, unicast, id 7
            "a5 5a 12 00 01 01 02 01 00 07 00 00 00 "
            "07 00 01 c4 09 f4 01 32 00 "  # id 7, right antenna, 2500 mV, 500 ms, 50 Hz
            + " ".join(f"{b:02x}" for b in struct.pack("<H", crc16(data[4:-2])))
        )
    )


def test_frames_split_across_reads_and_back_to_back():
    stream = b"".join(encode(f) for f in FRAMES)
    decoder = FrameDecoder()
    out = []
    for k in range(0, len(stream), 7):
        out += decoder.feed(stream[k : k + 7])
    assert out == FRAMES


def test_a_lost_byte_resynchronises_on_the_next_frame():
    a, b = encode(FRAMES[0]), encode(FRAMES[1])
    decoder = FrameDecoder()
    assert decoder.feed(a[:5] + a[6:] + b) == [FRAMES[1]]
    assert decoder.errors["bad_crc"] + decoder.errors["bad_length"] >= 1


def test_bad_crc_wrong_version_and_oversize_are_counted():
    good = bytearray(encode(FRAMES[3]))
    bad_crc = bytes(good[:-1]) + bytes([good[-1] ^ 0xFF])
    inner = bytearray(good[4:-2])
    inner[0] = PROTOCOL_VERSION + 1
    wrong_version = (
        b"\xa5\x5a"
        + struct.pack("<H", len(inner))
        + bytes(inner)
        + struct.pack("<H", crc16(bytes(inner)))
    )
    oversize = b"\xa5\x5a" + struct.pack("<H", 4000) + b"\x00" * 20
    decoder = FrameDecoder()
    assert decoder.feed(bad_crc + wrong_version + oversize + bytes(good)) == [FRAMES[3]]
    assert decoder.errors["bad_crc"] == 1 and decoder.errors["bad_version"] == 1
    assert decoder.errors["bad_length"] >= 1


def test_payload_that_does_not_fit_its_type_is_counted():
    inner = (
        bytes([PROTOCOL_VERSION, 0x02, 0, 0, 2]) + b"\xff" * 4 + bytes([3]) + b"\x00" * 9
    )  # says 3, has 1
    frame = b"\xa5\x5a" + struct.pack("<H", len(inner)) + inner + struct.pack("<H", crc16(inner))
    decoder = FrameDecoder()
    assert decoder.feed(frame) == [] and decoder.errors["bad_payload"] == 1


@pytest.mark.parametrize(
    "frame",
    [
        Frame(0, StimulusBatch(tuple([CMD] * 27))),
        Frame(0, Stimulus(StimulusCommand(7, Channel.CERCI, 70000, 500, 50))),
        Frame(0, Stimulus(StimulusCommand(-1, Channel.CERCI, 100, 500, 50))),
    ],
)
def test_encoder_refuses_what_the_wire_cannot_carry(frame):
    with pytest.raises(ProtocolError):
        encode(frame)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=600))
def test_random_bytes_never_raise(data):
    decoder = FrameDecoder()
    decoder.feed(data)
    assert len(decoder.buffer) <= MAX_FRAME_BYTES


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300), st.sampled_from(FRAMES), st.integers(0, 40))
def test_a_valid_frame_after_garbage_is_found(garbage, frame, cut):
    data = encode(frame)
    decoder = FrameDecoder()
    decoder.feed(garbage + data[: max(0, len(data) - cut)])  # garbage, then a truncated frame ...
    found = decoder.feed(data[max(0, len(data) - cut) :] + data)  # ... its rest and a whole one
    assert frame in found


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(FRAMES), st.integers(0, 200), st.integers(0, 255))
def test_corrupted_frames_never_raise_and_never_decode_wrong(frame, index, value):
    data = bytearray(encode(frame))
    data[index % len(data)] = value
    found = FrameDecoder().feed(bytes(data))
    assert found in ([], [frame])
