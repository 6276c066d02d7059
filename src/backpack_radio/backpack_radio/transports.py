"""Byte transports to a base station: serial (pyserial), UDP, and a dry run that acks itself.

All are non-blocking and turn every OS or device error into :class:`LinkError`, which the
driver answers by reporting the link down and reconnecting with back-off.
"""

from __future__ import annotations

import contextlib
import socket

import serial

from cyborg_common.radio_protocol import BASE_STATION_ID, Ack, Frame, FrameDecoder, encode

from .driver import LinkError


class SerialTransport:
    """A radio dongle on a (USB) serial port."""

    def __init__(self, port: str, baud: int):
        self.port, self.baud = port, baud
        self._serial: serial.Serial | None = None

    def open(self) -> None:
        """Open the serial device, for this process alone (a second radio, or a terminal
        program, on the same dongle would interleave frames); LinkError if it is not there or
        is taken."""
        try:
            self._serial = serial.Serial(
                self.port, self.baud, timeout=0, write_timeout=0.1, exclusive=True
            )
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkError(f"cannot open {self.port}: {exc}") from None

    def close(self) -> None:
        """Close the device."""
        if self._serial is not None:
            with contextlib.suppress(serial.SerialException, OSError):
                self._serial.close()
            self._serial = None

    def write(self, data: bytes) -> None:
        """Write the bytes; LinkError if the device went away."""
        if self._serial is None:
            raise LinkError("serial port not open")
        try:
            self._serial.write(data)
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"write to {self.port} failed: {exc}") from None

    def read(self) -> bytes:
        """What the device sent since the last call; never blocks."""
        if self._serial is None:
            raise LinkError("serial port not open")
        try:
            return self._serial.read(self._serial.in_waiting or 1)
        except (serial.SerialException, OSError, TypeError) as exc:
            # pyserial raises TypeError when the device vanished under an open port
            raise LinkError(f"read from {self.port} failed: {exc}") from None


class UdpTransport:
    """A networked base station (or arena_sim's simulated one) over UDP.

    Datagrams from any address but ``remote`` are dropped and counted in ``foreign_dropped``.
    """

    def __init__(self, remote: tuple[str, int], local: tuple[str, int] = ("127.0.0.1", 0)):
        self.remote = (socket.gethostbyname(remote[0]), remote[1])
        self.local = local
        self.foreign_dropped = 0
        self._sock: socket.socket | None = None

    @property
    def local_address(self) -> tuple[str, int] | None:
        """The bound (host, port), or None while closed."""
        return self._sock.getsockname() if self._sock else None

    def open(self) -> None:
        """Bind the local socket; LinkError if it cannot be bound."""
        try:
            sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            sock.setblocking(False)
            sock.bind(self.local)
        except OSError as exc:
            raise LinkError(f"cannot bind UDP {self.local}: {exc}") from None
        self._sock = sock

    def close(self) -> None:
        """Close the socket."""
        if self._sock is not None:
            self._sock.close()
            self._sock = None

    def write(self, data: bytes) -> None:
        """Send the bytes to the base station; LinkError on a socket error."""
        if self._sock is None:
            raise LinkError("UDP socket not open")
        try:
            self._sock.sendto(data, self.remote)
        except BlockingIOError:
            pass  # the kernel buffer is full: a lost datagram, as on any lossy link
        except OSError as exc:
            raise LinkError(f"send to {self.remote} failed: {exc}") from None

    def read(self) -> bytes:
        """Datagrams from the base station since the last call (others are dropped and counted)."""
        if self._sock is None:
            raise LinkError("UDP socket not open")
        chunks = []
        while True:
            try:
                data, source = self._sock.recvfrom(65535)
            except (BlockingIOError, ConnectionRefusedError):
                break  # nothing more; a refused port shows as missing acks, not as an error
            except OSError as exc:
                raise LinkError(f"receive failed: {exc}") from None
            if source != self.remote:
                self.foreign_dropped += 1
                continue
            chunks.append(data)
        return b"".join(chunks)


class DryRunTransport:
    """Sends nowhere and acks every frame itself: for replays and trials without a radio."""

    def __init__(self) -> None:
        self._decoder = FrameDecoder()
        self._replies = bytearray()
        self._sequence = 0

    def open(self) -> None:
        """Nothing to open."""
        self._replies.clear()

    def close(self) -> None:
        """Nothing to close."""
        pass

    def write(self, data: bytes) -> None:
        """Keep the bytes (for tests and replays); nothing is sent."""
        for frame in self._decoder.feed(data):
            self._replies += encode(Frame(self._sequence, Ack(frame.sequence, BASE_STATION_ID)))
            self._sequence = (self._sequence + 1) & 0xFFFF

    def read(self) -> bytes:
        """Nothing ever arrives."""
        out, self._replies = bytes(self._replies), bytearray()
        return out
