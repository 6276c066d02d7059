"""Frames of a motion-capture system through libmotioncapture, without rclpy.

libmotioncapture (IMRCLab; the ``motioncapture`` wheel on PyPI) speaks VICON's DataStream SDK,
OptiTrack's NatNet, Qualisys' RT protocol, VRPN, NOKOV, FZMotion and Motion Analysis, and has a
``mock`` system of fixed rigid bodies. :class:`SystemSource` holds one connection;
:meth:`SystemSource.next_frame` blocks until the system's next frame and returns every rigid body
it shows, in the system's own coordinates (the bridge places them in the arena frame, once).

libmotioncapture's ``connect`` and ``waitForNextFrame`` wait for the system without a deadline,
holding the GIL (VICON's and OptiTrack's clients wait for ever on an address where nothing
answers), and its VRPN client reports empty frames, about 200 a second, where no server is. So a
node reads a system through :class:`SystemFeed`: the connection in a child process that can be
left and killed, its frames through a pipe, each wait with a deadline. For OptiTrack, whose NatNet
server can be asked first, :func:`natnet_server_answers` does, so that a wrong address is named.
"""

from __future__ import annotations

import contextlib
import ctypes
import ipaddress
import multiprocessing
import signal
import socket
import struct
import time
from collections.abc import Callable, Mapping
from multiprocessing.connection import Connection

import numpy as np

from cyborg_common.mocap_frame import PoseFrame

__all__ = [
    "NATNET_ANSWER_TIMEOUT",
    "SYSTEMS",
    "SystemFeed",
    "SystemSource",
    "address_of",
    "check_options",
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
# each system's port where the options name none, as its vendor documents it: VICON DataStream
# (TCP), VRPN (TCP and UDP), Qualisys QTM's real-time protocol (TCP), OptiTrack NatNet commands
DEFAULT_PORTS = {"vicon": 801, "vrpn": 3883, "qualisys": 22222, "optitrack": NATNET_COMMAND_PORT}
FEED_STOP_GRACE = 1.0  # s the child process has to end on SIGTERM before it is killed
PR_SET_PDEATHSIG = 1  # Linux prctl: a signal for this process when its parent dies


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


def check_options(system: str, options: Mapping[str, str]) -> None:
    """ValueError naming what is wrong with connection ``options`` for ``system`` as parameters
    (a network fault is found only by connecting)."""
    if system not in SYSTEMS:
        raise ValueError(f"system must be one of {', '.join(SYSTEMS)}, got {system!r}")
    if system == "optitrack":
        port = options.get("port_command", str(NATNET_COMMAND_PORT))
        if not port.isdigit():
            raise ValueError(f"port_command must be a port number, got {port!r}")
        host = options.get("hostname", "localhost")
        try:
            ipaddress.ip_address(host)
        except ValueError:
            raise ValueError(f"OptiTrack's hostname must be an IP address, got {host!r}") from None


def address_of(system: str, options: Mapping[str, str]) -> str:
    """host:port of the system, as the connection options give it (or its default port)."""
    host = options.get("hostname", "") or "localhost"
    port = options.get("port_command" if system == "optitrack" else "port")
    if ":" in host or (port is None and system not in DEFAULT_PORTS):
        return host
    return f"{host}:{port or DEFAULT_PORTS[system]}"


def natnet_server_answers(host: str, port: int, timeout: float = NATNET_ANSWER_TIMEOUT) -> None:
    """Ask the NatNet server at ``host``:``port`` (UDP; ``host`` an IP address: libmotioncapture
    takes no names) for its server info, as libmotioncapture will; ConnectionError when nothing
    answers within ``timeout`` s."""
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
    ``name(x,y,z,qw,qx,qy,qz);...``). ValueError for options that cannot be right
    (:func:`check_options`), ConnectionError when it cannot connect; either may also never come
    (see the module docstring: :class:`SystemFeed` waits with a deadline)."""

    def __init__(self, system: str, options: Mapping[str, str]):
        check_options(system, options)
        import motioncapture  # only a node that drives a system needs the native library

        if system == "optitrack":
            natnet_server_answers(
                options.get("hostname", "localhost"),
                int(options.get("port_command", NATNET_COMMAND_PORT)),
            )
        try:
            self._system = motioncapture.connect(system, dict(options))
        except RuntimeError as exc:
            raise ConnectionError(
                f"cannot connect to {system} at {address_of(system, options)}: {exc}"
            ) from None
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


def _serve(system: str, options: dict[str, str], pipe: Connection) -> None:
    """The child process of a :class:`SystemFeed`: connect, then send each frame's bodies
    (names, positions, orientations), or the reason it could not connect, until the parent
    goes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    # a parent killed outright leaves no process blocked in libmotioncapture behind (not on
    # Linux: the parent's close() is the only end)
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    try:
        source = SystemSource(system, options)
    except (ConnectionError, ValueError) as exc:
        pipe.send(str(exc))
        return
    try:
        while True:
            frame = source.next_frame(time.monotonic)
            pipe.send((frame.body_names, frame.position, frame.orientation))
    except (BrokenPipeError, EOFError):  # the parent has gone
        return


class SystemFeed:
    """A :class:`SystemSource` in a child process, its frames through a pipe, each wait with a
    deadline (see the module docstring). ValueError for options that cannot be right, before
    anything starts; :meth:`next_frame` raises ConnectionError when the system could not be
    connected or the feed ended."""

    def __init__(self, system: str, options: Mapping[str, str]):
        check_options(system, options)
        self.system, self.address = system, address_of(system, options)
        context = multiprocessing.get_context("spawn")  # no copy of the parent's threads
        self._pipe, child = context.Pipe(duplex=False)
        self._process = context.Process(
            target=_serve, args=(system, dict(options), child), daemon=True
        )
        self._process.start()
        child.close()
        self.frames = 0  # frames taken since connecting

    def next_frame(self, clock: Callable[[], float], timeout: float) -> PoseFrame | None:
        """The system's next frame, stamped on receipt with ``clock()`` (s); None when none
        came within ``timeout`` s."""
        try:
            if not self._pipe.poll(timeout):
                return None
            message = self._pipe.recv()
        except (EOFError, OSError):
            raise ConnectionError(
                f"the connection to {self.system} at {self.address} ended "
                f"(its process exited, {self._process.exitcode})"
            ) from None
        if isinstance(message, str):
            raise ConnectionError(message)
        names, position, orientation = message
        self.frames += 1
        return PoseFrame(clock(), self.frames, names, position, orientation)

    def close(self) -> None:
        """End the child process (libmotioncapture may be blocked in it), killing it if need be."""
        self._process.terminate()
        self._process.join(FEED_STOP_GRACE)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()
        self._pipe.close()
