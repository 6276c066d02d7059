"""A base station on a real pseudo-terminal, for tests: the radio's serial transport opens the
pty's slave by a stable name, and the peer acks every frame it decodes."""

from __future__ import annotations

import os
import select
import threading
from pathlib import Path

from cyborg_common.radio_protocol import Ack, Frame, FrameDecoder, StimState, Telemetry, encode


class PtyPeer:
    """The base station end of a pty: acks every frame, sends telemetry for backpack 1.
    ``link`` is a symlink to the slave, as udev gives a dongle a stable name.
    """

    def __init__(self, link: Path):
        self.link = link
        self.frames: list[Frame] = []
        self._stop = threading.Event()
        self.master, slave = os.openpty()
        name = os.ttyname(slave)
        os.close(slave)  # pyserial opens the slave by name
        link.unlink(missing_ok=True)
        link.symlink_to(name)
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        decoder = FrameDecoder()
        while not self._stop.is_set():
            ready, _, _ = select.select([self.master], [], [], 0.02)
            if not ready:
                continue
            try:
                data = os.read(self.master, 4096)
            except OSError:  # no slave open at the moment
                self._stop.wait(0.01)
                continue
            for f in decoder.feed(data):
                self.frames.append(f)
                os.write(
                    self.master,
                    encode(Frame(0, Ack(f.sequence)))
                    + encode(Frame(0, Telemetry(1, 3700, 250, f.sequence, StimState.IDLE))),
                )

    def vanish(self) -> None:
        self._stop.set()
        self._thread.join()
        os.close(self.master)
        self.link.unlink()
