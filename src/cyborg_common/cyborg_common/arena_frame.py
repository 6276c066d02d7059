"""The arena frame, and where it lies in a motion-capture system's coordinates (no rclpy).

Every node works in the arena frame: x and y on the field (m, the origin at a corner of the
paper's 3.5 m square), z up. A lab's mocap system has its own origin, axes and up axis (Vicon,
Qualisys and VRPN servers stream Z up; OptiTrack Motive streams Y up by default). The
``arena_frame.*`` parameters (config/swarm.yaml, read by every node) say where the arena lies in
the mocap's coordinates; :meth:`ArenaFrame.from_mocap` maps poses into the arena frame once, where
mocap enters the graph (mocap_bridge), and the field's bounds bound the goals an operator may set.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .parameter import FINITE, Check, check_fields, from_values, one_of, param

__all__ = ["UP_AXES", "ArenaFrame", "arena_frame_from_values", "goal_refusal"]

UP_AXES = ("z", "y")  # the mocap's up axis

BOUNDS = Check(
    lambda v: len(v) == 4 and all(map(math.isfinite, v)) and v[0] < v[1] and v[2] < v[3],
    "finite [x_min, x_max, y_min, y_max] with x_min < x_max and y_min < y_max",
)
# tf2's rule for frame names: no leading slash (and none empty)
FRAME_NAME = Check(
    lambda v: isinstance(v, str) and v != "" and not v.startswith("/"),
    "a non-empty frame name without a leading /",
)
POINT = Check(
    lambda v: len(v) == 3 and all(map(math.isfinite, v)), "three finite numbers [x, y, z]"
)


def _quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a * b of quaternions (x, y, z, w) in rows (broadcasting)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ),
        axis=-1,
    )


@dataclass(frozen=True)
class ArenaFrame:
    """The field's bounds in the arena frame and the arena frame's placement in the mocap's."""

    SECTION: ClassVar[str] = "arena_frame."

    bounds: tuple[float, float, float, float] = param(
        "m, [x_min, x_max, y_min, y_max] of the field in the arena frame", BOUNDS
    )
    origin: tuple[float, float, float] = param(
        "m, [x, y, z] of the arena frame's origin (a corner of the field, on the floor) in the "
        "mocap's coordinates",
        POINT,
    )
    yaw: float = param(
        "rad, the angle from the mocap's horizontal x axis to the arena's x axis, "
        "counter-clockwise seen from above",
        FINITE,
    )
    up: str = param(
        "the mocap's up axis: z (Vicon, Qualisys, VRPN) or y (OptiTrack)", one_of(*UP_AXES)
    )
    name: str = param(
        "the arena frame's name: the frame_id of what the graph publishes in arena coordinates "
        "(/swarm/state, plans, goals, the simulator's truth, the live view's scene)",
        FRAME_NAME,
    )
    # the rotation from mocap to arena axes (a matrix), as its levelling and its turn about up
    # (quaternions x, y, z, w)
    _rotation: np.ndarray = field(init=False, repr=False, compare=False)
    _level: np.ndarray = field(init=False, repr=False, compare=False)
    _turn: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_fields(self)
        # Y up to Z up: +90 deg about x (mocap y becomes up, mocap z becomes -y)
        level = np.eye(3) if self.up == "z" else np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float)
        q_level = (
            np.array([0.0, 0.0, 0.0, 1.0])
            if self.up == "z"
            else np.array([math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)])
        )
        c, s = math.cos(-self.yaw), math.sin(-self.yaw)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        q_turn = np.array([0.0, 0.0, math.sin(-self.yaw / 2), math.cos(-self.yaw / 2)])
        object.__setattr__(self, "_rotation", turn @ level)
        object.__setattr__(self, "_level", q_level)
        object.__setattr__(self, "_turn", q_turn)

    @property
    def identity(self) -> bool:
        """Whether the arena frame is the mocap's (nothing to map)."""
        return self.up == "z" and self.yaw == 0.0 and not any(self.origin)

    def from_mocap(
        self, position: np.ndarray, orientation: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Poses in the mocap's coordinates ((..., 3) m; (..., 4) quaternions x, y, z, w) in the
        arena frame. A body's own axes are taken as the mocap system defines them on creation,
        aligned with its world axes: levelling a Y-up system levels the body's axes too (a body
        at rest on the floor has an upright orientation in the arena either way), and the turn
        about up turns its heading. Element by element (no matrix product, whose rounding may
        depend on the array's shape), so a pose maps the same alone or among many."""
        if self.identity:
            return position, orientation
        d = position - np.asarray(self.origin)
        r = self._rotation
        arena = np.stack(
            [d[..., 0] * r[i, 0] + d[..., 1] * r[i, 1] + d[..., 2] * r[i, 2] for i in range(3)],
            axis=-1,
        )
        unlevel = self._level * np.array([-1.0, -1.0, -1.0, 1.0])
        levelled = _quaternion_product(_quaternion_product(self._level, orientation), unlevel)
        return arena, _quaternion_product(self._turn, levelled)

    def contains(self, x: Any, y: Any, margin: float = 0.0) -> Any:
        """Whether (x, y) (m, arena frame; floats or arrays) lies on the field, or within
        ``margin`` m of it."""
        x0, x1, y0, y1 = self.bounds
        return (x0 - margin <= x) & (x <= x1 + margin) & (y0 - margin <= y) & (y <= y1 + margin)


def goal_refusal(frame: ArenaFrame, x: float, y: float, frame_id: str = "") -> str | None:
    """Why an operator's goal (m, in the frame ``frame_id``; '' for the arena frame) cannot be
    taken, or None: it must be in the arena frame (no transform is looked up: a goal in the
    mocap's frame would be misplaced by the arena's placement), finite and on the field (a leader
    sent beyond it would walk into the wall)."""
    if frame_id not in ("", frame.name):
        return f"it is in frame {frame_id!r}; goals are in the arena frame {frame.name!r}"
    if not (math.isfinite(x) and math.isfinite(y)):
        return f"({x:g}, {y:g}) is not finite"
    if not frame.contains(x, y):
        x0, x1, y0, y1 = frame.bounds
        return f"({x:g}, {y:g}) m is outside the field [{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] m"
    return None


def arena_frame_from_values(values: Mapping[str, Any]) -> ArenaFrame:
    """The arena frame from the ``arena_frame.*`` parameter values; ValueError names a bad one."""
    return from_values(
        ArenaFrame,
        {
            **values,
            "arena_frame.bounds": tuple(values["arena_frame.bounds"]),
            "arena_frame.origin": tuple(values["arena_frame.origin"]),
        },
    )
