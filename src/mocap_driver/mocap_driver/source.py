"""Frames of a motion-capture system through libmotioncapture, without rclpy.

libmotioncapture (IMRCLab; the ``motioncapture`` wheel on PyPI) speaks VICON's DataStream SDK,
OptiTrack's NatNet, Qualisys' RT protocol, VRPN, NOKOV, FZMotion and Motion Analysis, and has a
``mock`` system of fixed rigid bodies. :class:`SystemSource` holds one connection;
:meth:`SystemSource.next_frame` blocks until the system's next frame and returns every rigid body
it shows, in the system's own coordinates (the bridge places them in the arena frame, once).

libmotioncapture's ``connect`` waits for the system without a deadline and holds the GIL while it
waits: for OptiTrack, whose NatNet server we can ask first, :func:`natnet_server_answers` does, so
a wrong address is an error in seconds rather than a process that hangs.
"""

from __future__ import annotations

import ipaddress
import socket
import struct
from collections.abc import Callable, Mapping

import numpy as np

from cyborg_common.mocap_frame import PoseFrame

__all__ = [
    "NATNET_ANSWER_TIMEOUT",
    "SYSTEMS",
    "SystemSource",
    "natnet_server_answers",
    "parse_options",
]

SYSTEMS = (
    "mock",
    "vicon",
    "optitrack",
    "optitrack_closed_source",
    "qualisys",
    "vrpn",
    "nokov",
    "fzmotion",
    "motionanalysis",
)
"""The ``system`` names libmotioncapture 1.1 connects to."""
NATNET_COMMAND_PORT = 1510  # Motive's default, libmotioncapture's too
NATNET_ANSWER_TIMEOUT = 2.0  # s: Motive answers a connect in milliseconds on a lab's network
NAT_CONNECT, NAT_SERVERINFO = 0, 1  # NatNet's message ids (a request, and its answer)


def parse_options(text: str) -> dict[str, str]:
    """libmotioncapture's connection options from ``key=value;...`` (e.g.
    ``port_command=1510;interface_ip=0.0.0.0``); ValueError names an entry that is not one."""
    options = {}
    for entry in filter(None, (e.strip() for e in text.split(";"))):
        key, sep, value = entry.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"a connection option is key=value, got {entry!r}")
        options[key.strip()] = value.strip()
    return options


def natnet_server_answers(host: str, port: int, timeout: float = NATNET_ANSWER_TIMEOUT) -> None:
    """Ask the NatNet server at ``host``:``port`` (UDP) for its server info, as libmotioncapture
    will; ConnectionError when ``host`` is no IP address (libmotioncapture takes no names) or
    nothing answers within ``timeout`` s."""
    try:
        ipaddress.ip_address(host)
    except ValueError:
        raise ConnectionError(f"OptiTrack's hostname must be an IP address, got {host!r}") from None
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.settimeout(timeout)
        try:
            sock.sendto(struct.pack("<HH", NAT_CONNECT, 0), (host, port))
            while True:
                answer = sock.recv(2048)
                if len(answer) >= 2 and struct.unpack_from("<H", answer)[0] == NAT_SERVERINFO:
                    return
        except OSError as exc:  # a timeout, or the port refused
            raise ConnectionError(
                f"no NatNet server answered at {host}:{port} within {timeout:g} s "
                f"({exc or 'timed out'}): is Motive streaming to this machine?"
            ) from None


class SystemSource:
    """One connection to a mocap system (``system`` one of :data:`SYSTEMS`; ``options`` as
    libmotioncapture takes them, e.g. ``hostname``, or the mock's ``rigid_bodies``:
    ``name(x,y,z,qw,qx,qy,qz);...``). ConnectionError when it cannot connect."""

    def __init__(self, system: str, options: Mapping[str, str]):
        if system not in SYSTEMS:
            raise ConnectionError(f"system must be one of {', '.join(SYSTEMS)}, got {system!r}")
        import motioncapture  # only a node that drives a system needs the native library

        if system == "optitrack":
            port = options.get("port_command", str(NATNET_COMMAND_PORT))
            if not port.isdigit():
                raise ConnectionError(f"port_command must be a port number, got {port!r}")
            natnet_server_answers(options.get("hostname", "localhost"), int(port))
        try:
            self._system = motioncapture.connect(system, dict(options))
        except RuntimeError as exc:
            raise ConnectionError(f"cannot connect to {system} ({dict(options)}): {exc}") from None
        self.frames = 0  # frames taken since connecting

    def next_frame(self, clock: Callable[[], float]) -> PoseFrame:
        """The system's next frame (blocks until it comes), stamped on receipt with ``clock()``
        (s). libmotioncapture's bindings do not give the system's own frame number: the frame's
        number is the frames taken since connecting."""
        self._system.waitForNextFrame()
        receive_time = clock()
        bodies = self._system.rigidBodies
        names = tuple(sorted(bodies))
        position = np.array([bodies[n].position for n in names], dtype=np.float64).reshape(-1, 3)
        rotations = [bodies[n].rotation for n in names]
        orientation = np.array([(q.x, q.y, q.z, q.w) for q in rotations], dtype=np.float64)
        self.frames += 1
        return PoseFrame(receive_time, self.frames, names, position, orientation.reshape(-1, 4))
