"""mocap_driver node: a mocap system's frames as cyborg_msgs/MocapFrame on ``mocap/frame``.

    ros2 run mocap_driver mocap_driver --ros-args -p system:=vicon -p hostname:=192.168.1.10

One MocapFrame per frame of the system, as it comes (the system's rate), every rigid body it
shows, stamped on receipt with the node's clock, in the system's own coordinates: mocap_bridge
(``input: frame``, its default) places them in the arena frame (``arena_frame.*``).

The system is read in a child process (:class:`~mocap_driver.source.SystemFeed`), so the node
never blocks in libmotioncapture and ends within a second on SIGINT or SIGTERM, whatever the
system does. It fails fast and says why: no frame showing a rigid body within ``frame_timeout``
s of starting (connecting included) is an error naming the system, host and port, exit code 1
(a network fault; exit code 2 for a bad parameter). Once streaming, a feed that shows no rigid
body for ``frame_timeout`` s is reported on /diagnostics and in the log (throttled), and one that
ends is an error, exit code 1.
"""

from __future__ import annotations

import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from cyborg_common.config import ConfigError, Defaults
from cyborg_common.mocap_frame import PoseFrame, fill_msg
from cyborg_common.parameter import POSITIVE, ParamSpec, one_of
from cyborg_common.ros.heartbeat import diagnostic_name
from cyborg_common.ros.node_main import main_for
from cyborg_common.ros.node_parameters import declare_parameters
from cyborg_common.ros.qos import MOCAP, RELIABLE
from cyborg_common.topics import DIAGNOSTICS
from cyborg_msgs.msg import MocapFrame

from .source import SYSTEMS, SystemFeed, parse_options

DEFAULTS = Defaults("mocap_driver.yaml", "mocap_driver")
SPECS = (
    ParamSpec("system", "the mocap system libmotioncapture connects to", one_of(*SYSTEMS)),
    ParamSpec("hostname", "address of the mocap system's PC or server ('' for the mock)"),
    ParamSpec(
        "options",
        "more of libmotioncapture's connection options, 'key=value;...' "
        "(e.g. OptiTrack: 'port_command=1510;interface_ip=0.0.0.0')",
    ),
    ParamSpec(
        "rigid_bodies",
        "the mock's fixed bodies: 'name(x,y,z,qw,qx,qy,qz);...' (m; other systems: unused)",
    ),
    ParamSpec("frame_topic", "topic of the MocapFrame messages (the bridge's frame_topic)"),
    ParamSpec("frame_id", "frame_id of the frames: the mocap's world frame (the bridge's)"),
    ParamSpec(
        "frame_timeout",
        "s for the first frame showing a rigid body (connecting included), and without one "
        "after which the feed is reported stopped",
        POSITIVE,
    ),
)
POLL = 0.1  # s: the longest wait on the feed, so that a signal or a stop is seen at once
STATUS_PERIOD = 1.0  # s between the feed's statuses on /diagnostics
SHUTDOWN_GRACE = 0.5  # s a signal's shutdown may trail the end of the feed it caused


class MocapDriver(Node):
    """The driver as a node (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__("mocap_driver")
        values = declare_parameters(self, SPECS, DEFAULTS.load())
        try:
            options = parse_options(values["options"])
        except ValueError as exc:
            raise ConfigError(f"options: {exc}") from None
        if values["hostname"]:
            options["hostname"] = values["hostname"]
        if values["system"] == "mock":
            options["rigid_bodies"] = values["rigid_bodies"]
        self.timeout = values["frame_timeout"]
        try:
            self.feed = SystemFeed(values["system"], options)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        self.get_logger().info(f"connecting to {self.feed.system} at {self.feed.address}")
        try:
            first = self._first_frame()
        except BaseException:
            self.feed.close()
            raise
        self.frame_id = values["frame_id"]
        self.pub = self.create_publisher(MocapFrame, values["frame_topic"], MOCAP)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, RELIABLE)
        self.last_seen = time.monotonic()  # s, when a frame last showed a rigid body
        self.failure: str | None = None  # why the feed ended
        self.pub.publish(fill_msg(MocapFrame(), first, self.frame_id))
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._stream, daemon=True)
        self._reader.start()
        self.create_timer(STATUS_PERIOD, self._status)
        self.get_logger().info(f"streaming {self.feed.system} frames on {self.pub.topic_name}")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _first_frame(self) -> PoseFrame:
        """The first frame showing a rigid body; ConnectionError naming the system when none
        comes within ``frame_timeout`` s; a signal ends the wait at once."""
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if not self.context.ok():
                raise ExternalShutdownException()
            try:
                frame = self.feed.next_frame(self._now, POLL)
            except ConnectionError as exc:
                raise self._ended(exc) from None
            if frame is not None and len(frame):
                return frame
        raise ConnectionError(
            f"no frame showing a rigid body from {self.feed.system} at {self.feed.address} "
            f"within {self.timeout:g} s (frame_timeout): is the system on, streaming to this "
            "machine, at that address?"
        )

    def _stream(self) -> None:
        while not self._stop.is_set():
            try:
                frame = self.feed.next_frame(self._now, POLL)
            except ConnectionError as exc:
                self.failure = str(exc)
                return
            if frame is None:
                continue
            if len(frame):
                self.last_seen = time.monotonic()
            if self.context.ok():
                self.pub.publish(fill_msg(MocapFrame(), frame, self.frame_id))

    def _ended(self, error: ConnectionError) -> Exception:
        """What a feed that ended means: a shutdown, when a signal that ends the node ended its
        feed's process too (SIGTERM to the process group), else ``error``."""
        deadline = time.monotonic() + SHUTDOWN_GRACE
        while self.context.ok() and time.monotonic() < deadline:
            time.sleep(0.01)
        return error if self.context.ok() else ExternalShutdownException()

    def _status(self) -> None:
        """The feed on /diagnostics; a feed that ended ends the node (exit code 1)."""
        if self.failure is not None:
            raise self._ended(ConnectionError(self.failure))
        quiet = time.monotonic() - self.last_seen
        stopped = quiet > self.timeout
        if stopped:
            self.get_logger().warning(
                f"no rigid body from {self.feed.system} at {self.feed.address} for {quiet:.0f} s",
                throttle_duration_sec=10.0,
            )
        diag = DiagnosticArray()
        diag.header.stamp = self.get_clock().now().to_msg()
        diag.status.append(
            DiagnosticStatus(
                level=DiagnosticStatus.ERROR if stopped else DiagnosticStatus.OK,
                name=diagnostic_name(self, "feed"),
                message=f"no rigid body for {quiet:.0f} s" if stopped else "streaming",
                hardware_id=f"{self.feed.system} {self.feed.address}",
                values=[
                    KeyValue(key="frames", value=str(self.feed.frames)),
                    KeyValue(key="s_since_a_rigid_body", value=f"{quiet:.1f}"),
                ],
            )
        )
        self.diag_pub.publish(diag)

    def destroy_node(self) -> None:
        """Stop the reader (within POLL s) and the feed's process, then the node."""
        if getattr(self, "_reader", None) is not None:
            self._stop.set()
            self._reader.join(timeout=1.0)
        if getattr(self, "feed", None) is not None:
            self.feed.close()
        super().destroy_node()


def main() -> None:
    """Run the mocap_driver node."""
    main_for(MocapDriver)
