"""A radio base station over UDP for graph tests: it acks every frame and reports telemetry for
every backpack, like arena_sim's, and records what it received; and the stimulus rounds a test
sends."""

from __future__ import annotations

import socket
import threading
import time

from cyborg_common.contract import StimulusKind
from cyborg_common.pulse import Pulse
from cyborg_common.radio_protocol import (
    Ack,
    Frame,
    FrameDecoder,
    StimState,
    StimulusBatch,
    StopAll,
    Telemetry,
    encode,
)
from cyborg_msgs.msg import StimulusRound

from .rounds import stimulus_round_msg


class UdpBaseStation:
    """Acks every frame and reports telemetry for every backpack, like arena_sim's base station."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.port = self.sock.getsockname()[1]
        self.frames: list[tuple[float, Frame]] = []
        self.acking = True  # False: a radio outage, frames arrive and nothing answers
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        decoder = FrameDecoder()
        while not self._stop.is_set():
            try:
                data, peer = self.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for f in decoder.feed(data):
                self.frames.append((time.monotonic(), f))
                if not self.acking:
                    continue
                reply = encode(Frame(0, Ack(f.sequence)))
                reply += b"".join(
                    encode(Frame(0, Telemetry(i, 3800, 255, f.sequence, StimState.IDLE)))
                    for i in range(20)
                )
                self.sock.sendto(reply, peer)

    def commands(self):
        return [
            c for _, f in self.frames if isinstance(f.body, StimulusBatch) for c in f.body.commands
        ]

    def stops_after(self, t: float) -> list[float]:
        return [ts for ts, f in self.frames if isinstance(f.body, StopAll) and ts >= t]

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.sock.close()


def pulse(cid: int, amplitude: float, kind: StimulusKind = StimulusKind.LEFT) -> Pulse:
    """A 0.5 s, 50 Hz pulse train for ``cid`` of ``amplitude`` (V)."""
    return Pulse(cid, kind, amplitude, 0.5, 50.0, 0.7, 0.01)


def stimulus(cid: int, amplitude: float, kind: StimulusKind = StimulusKind.LEFT) -> StimulusRound:
    """A tracker's round of one :func:`pulse`."""
    return stimulus_round_msg(pulse(cid, amplitude, kind))
