"""A stand-in OptiTrack Motive NatNet server on loopback, for the mocap driver's tests.

Written from NatNet's published packet description (OptiTrack's NatNet SDK documentation,
"NatNet: Data Types" and the packet layout its SDK's PacketClient sample decodes) for NatNet 4.1
(Motive 3.1 and later), unicast: a client sends NAT_CONNECT to the command port and is answered
with NAT_SERVERINFO (which names the data port), asks NAT_REQUEST_MODELDEF and is answered with
the rigid bodies' descriptions (NAT_MODELDEF), then receives NAT_FRAMEOFDATA packets on the data
port at the stand-in's rate. All little-endian. Only rigid bodies are streamed; every other data
set is present and empty, as Motive sends it with nothing else in the scene.

Poses are Motive's defaults: Y up, metres, quaternions (x, y, z, w).

libmotioncapture's ``connect`` holds the GIL while it waits for the server's answers, so the
stand-in runs in a process of its own (:func:`natnet_standin`; ``python natnet_server.py``).
"""

from __future__ import annotations

import argparse
import math
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from swarm_experiment.sim_run import free_udp_port

NAT_CONNECT, NAT_SERVERINFO, NAT_REQUEST_MODELDEF, NAT_MODELDEF, NAT_FRAMEOFDATA = 0, 1, 4, 5, 7
NATNET_VERSION = (4, 1, 0, 0)
MOTIVE_VERSION = (3, 1, 0, 0)
CLOCK_HZ = 10_000_000  # ticks per second of the high-resolution timestamps

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float], bool]
"""m position, quaternion (x, y, z, w), and whether Motive tracked the body this frame."""


def _packet(message: int, payload: bytes) -> bytes:
    return struct.pack("<HH", message, len(payload)) + payload


def server_info(data_port: int) -> bytes:
    """NAT_SERVERINFO: the application's name, its and NatNet's versions, the clock's rate, the
    data port, unicast."""
    payload = b"Motive".ljust(256, b"\0") + bytes(MOTIVE_VERSION) + bytes(NATNET_VERSION)
    payload += struct.pack("<QH?4B", CLOCK_HZ, data_port, False, 239, 255, 42, 99)
    return _packet(NAT_SERVERINFO, payload)


def model_definitions(bodies: dict[str, int]) -> bytes:
    """NAT_MODELDEF: one rigid-body description (type 1) per body, no markers, no offset."""
    payload = struct.pack("<i", len(bodies))
    for name, body_id in bodies.items():
        description = name.encode() + b"\0" + struct.pack("<ii3fi", body_id, -1, 0, 0, 0, 0)
        payload += struct.pack("<ii", 1, len(description)) + description
    return _packet(NAT_MODELDEF, payload)


def frame_of_data(frame_number: int, t: float, poses: dict[int, Pose]) -> bytes:
    """NAT_FRAMEOFDATA at time ``t`` (s): the rigid bodies' poses; no marker sets, markers,
    skeletons, assets, force plates or devices."""
    empty = struct.pack("<ii", 0, 0)  # a data set's count and byte size (NatNet 4.1)
    bodies = b"".join(
        struct.pack("<i7ffh", body_id, *position, *orientation, 0.0005, int(tracked))
        for body_id, (position, orientation, tracked) in poses.items()
    )
    ticks = int(t * CLOCK_HZ)
    payload = struct.pack("<iii", frame_number, 0, 0) + empty  # marker sets, other markers
    payload += struct.pack("<ii", len(poses), len(bodies)) + bodies
    payload += empty * 5  # skeletons, assets, labelled markers, force plates, devices
    payload += struct.pack("<IIdQQQhi", 0, 0, t, ticks, ticks + 20_000, ticks + 30_000, 0, 0)
    return _packet(NAT_FRAMEOFDATA, payload)


class NatNetServer:
    """Motive as libmotioncapture meets it: ``bodies`` (name: id) posed by ``pose(id, t)`` (t in
    s since the server started), streamed at ``rate`` Hz to every client that connected."""

    def __init__(self, bodies: dict[str, int], pose: Callable[[int, float], Pose], rate: float):
        self.bodies, self.pose, self.period = bodies, pose, 1.0 / rate
        self.command = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.command.bind(("127.0.0.1", 0))
        self.command.settimeout(0.1)
        self.command_port = self.command.getsockname()[1]
        # the client binds the data port: one below the ephemeral range, which another
        # process's sockets (a DDS participant's, say) could take before the client binds it
        self.data_port = free_udp_port()
        self.data = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.clients: set[str] = set()
        self.requests: list[int] = []  # the command ids received, in order
        self.frames_sent = 0
        self._stop = threading.Event()
        self._threads = [
            threading.Thread(target=self._answer, daemon=True),
            threading.Thread(target=self._stream, daemon=True),
        ]
        for thread in self._threads:
            thread.start()

    def _answer(self) -> None:
        while not self._stop.is_set():
            try:
                request, client = self.command.recvfrom(1024)
            except TimeoutError:
                continue
            if len(request) < 4:
                continue
            (message,) = struct.unpack_from("<H", request)
            self.requests.append(message)
            if message == NAT_CONNECT:
                self.command.sendto(server_info(self.data_port), client)
                self.clients.add(client[0])
            elif message == NAT_REQUEST_MODELDEF:
                self.command.sendto(model_definitions(self.bodies), client)

    def _stream(self) -> None:
        start = time.monotonic()
        next_frame = start
        while not self._stop.is_set():
            next_frame += self.period
            time.sleep(max(0.0, next_frame - time.monotonic()))
            t = time.monotonic() - start
            if not self.clients:
                continue
            self.frames_sent += 1
            ids = self.bodies.values()
            packet = frame_of_data(self.frames_sent, t, {i: self.pose(i, t) for i in ids})
            for client in list(self.clients):
                self.data.sendto(packet, (client, self.data_port))

    def close(self) -> None:
        """Stop answering and streaming."""
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=1.0)
        self.command.close()
        self.data.close()


def body_name(k: int) -> str:
    """The stand-in's k-th rigid body (NatNet id k + 1), named as the swarm names cyborg k."""
    return f"cyborg{k:02d}"


def standing(k: int) -> Pose:
    """Body k where the tests expect it, in Motive's Y-up coordinates: at x = 0.2 + 0.15 k m on
    the floor (y = 0.02 m up) and z = -1.0 m (the arena's y = 1.0 m once levelled), turned
    0.1 k rad about the up axis."""
    turn = 0.05 * k  # half the heading
    return (0.2 + 0.15 * k, 0.02, -1.0), (0.0, math.sin(turn), 0.0, math.cos(turn)), True


class StandIn:
    """A running stand-in server process: its command port, and how to stop it."""

    def __init__(self, process: subprocess.Popen, command_port: int):
        self.process, self.command_port = process, command_port


@contextmanager
def natnet_standin(bodies: int, rate: float, untracked: tuple[int, ...] = ()) -> Iterator[StandIn]:
    """A stand-in server of ``bodies`` :func:`standing` bodies at ``rate`` Hz in a process of its
    own (those ``untracked`` flagged as not tracked), killed on leaving."""
    command = [sys.executable, str(Path(__file__)), str(bodies), str(rate)]
    command += ["--untracked", ",".join(map(str, untracked))] if untracked else []
    process = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout is not None
        line = process.stdout.readline()  # "natnet COMMAND_PORT", once it listens
        if not line.startswith("natnet "):
            raise RuntimeError(f"the NatNet stand-in did not start: {line!r}")
        yield StandIn(process, int(line.split()[1]))
    finally:
        process.kill()
        process.wait(timeout=10)


def main() -> None:
    """Serve until killed: ``natnet_server.py BODIES RATE [--untracked K,...]``."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bodies", type=int)
    ap.add_argument("rate", type=float, help="Hz")
    ap.add_argument("--untracked", default="", help="bodies k flagged as not tracked")
    args = ap.parse_args()
    untracked = {int(k) for k in args.untracked.split(",") if k}

    def pose(body_id: int, t: float) -> Pose:
        position, orientation, _ = standing(body_id - 1)
        return position, orientation, body_id - 1 not in untracked

    server = NatNetServer({body_name(k): k + 1 for k in range(args.bodies)}, pose, args.rate)
    print(f"natnet {server.command_port}", flush=True)
    threading.Event().wait()


if __name__ == "__main__":
    main()
