"""cyborg_msgs/MocapFrame to and from arrays, without rclpy.

One frame of a multi-body motion-capture system: arena_sim writes it, mocap_bridge reads it, and
the headless graph hands it over in memory. Primitive arrays on the wire, as in
:mod:`cyborg_common.swarm_state`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from .stamps import seconds, to_parts
from .swarm_state import as_array

__all__ = ["MocapLayout", "PoseFrame", "fill_msg", "from_msg"]


class MocapLayout(str, Enum):
    """How a mocap source publishes: arena_sim's ``mocap.layout``, the bridge's ``input``."""

    FRAME = "frame"  # one cyborg_msgs/MocapFrame per frame, all bodies (multi-body drivers)
    POSES = "poses"  # one geometry_msgs/PoseStamped per body and frame (vrpn_mocap, Vicon)


@dataclass(frozen=True)
class PoseFrame:
    """The bodies one mocap frame shows, at its capture time."""

    stamp: float  # s, capture time
    frame_number: int  # frames since the source started
    body_names: tuple[str, ...]
    position: np.ndarray  # (k, 3) m, row i of body_names[i]
    orientation: np.ndarray  # (k, 4) quaternion x, y, z, w

    def __len__(self) -> int:
        return len(self.body_names)


def fill_msg(msg, frame: PoseFrame, frame_id: str):
    """Write ``frame`` into a cyborg_msgs/MocapFrame instance and return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(frame.stamp)
    msg.header.frame_id = frame_id
    msg.frame_number = frame.frame_number
    msg.body_names = list(frame.body_names)
    msg.position = as_array("d", frame.position.reshape(-1))
    msg.orientation = as_array("d", frame.orientation.reshape(-1))
    return msg


def from_msg(msg) -> PoseFrame:
    """Read a cyborg_msgs/MocapFrame (or anything with its fields).

    Raises ValueError when the arrays do not hold 3 and 4 values per named body, so a malformed
    frame is refused whole rather than misread body by body.
    """
    k = len(msg.body_names)
    position = np.asarray(msg.position, dtype=np.float64)
    orientation = np.asarray(msg.orientation, dtype=np.float64)
    if position.size != 3 * k or orientation.size != 4 * k:
        raise ValueError(
            f"MocapFrame of {k} bodies needs {3 * k} position and {4 * k} orientation values, "
            f"has {position.size} and {orientation.size}"
        )
    return PoseFrame(
        seconds(msg.header.stamp),
        int(msg.frame_number),
        tuple(msg.body_names),
        position.reshape(k, 3),
        orientation.reshape(k, 4),
    )
