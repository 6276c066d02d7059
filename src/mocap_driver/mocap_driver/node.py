"""mocap_driver node: a mocap system's frames as cyborg_msgs/MocapFrame on ``mocap/frame``.

    ros2 run mocap_driver mocap_driver --ros-args -p system:=vicon -p hostname:=192.168.1.10

One MocapFrame per frame of the system, as it comes (the system's rate), every rigid body it
shows, stamped on receipt with the node's clock, in the system's own coordinates: mocap_bridge
(``input: frame``, its default) places them in the arena frame (``arena_frame.*``). A thread waits
on the system, so the executor (and the heartbeat) never blocks on it.
"""

from __future__ import annotations

import threading

from rclpy.node import Node

from cyborg_common.config import ConfigError, Defaults
from cyborg_common.mocap_frame import fill_msg
from cyborg_common.node_main import main_for
from cyborg_common.node_parameters import declare_parameters
from cyborg_common.parameter import ParamSpec, one_of
from cyborg_common.qos import MOCAP
from cyborg_msgs.msg import MocapFrame

from .source import SYSTEMS, SystemSource, parse_options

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
)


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
        self.get_logger().info(f"connecting to {values['system']} {options.get('hostname', '')}")
        try:
            self.source = SystemSource(values["system"], options)
        except ConnectionError as exc:
            raise ConfigError(str(exc)) from None
        self.frame_id = values["frame_id"]
        self.pub = self.create_publisher(MocapFrame, values["frame_topic"], MOCAP)
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._stream, daemon=True)
        self._reader.start()
        self.get_logger().info(f"streaming {values['system']} frames on {self.pub.topic_name}")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _stream(self) -> None:
        while not self._stop.is_set():
            frame = self.source.next_frame(self._now)
            if self.context.ok():
                self.pub.publish(fill_msg(MocapFrame(), frame, self.frame_id))

    def destroy_node(self) -> None:
        """Stop the reader (within one frame), then the node."""
        self._stop.set()
        if getattr(self, "_reader", None) is not None:
            self._reader.join(timeout=1.0)
        super().destroy_node()


def main() -> None:
    """Run the mocap_driver node."""
    main_for(MocapDriver)
