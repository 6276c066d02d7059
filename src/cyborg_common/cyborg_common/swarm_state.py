"""cyborg_msgs/SwarmState to and from numpy arrays, without rclpy.

The message's hot path is primitive arrays: assigning an ``array.array`` to a sequence field
skips rosidl's per-element type check, and reading one back is a zero-copy ``np.frombuffer``.
"""

from __future__ import annotations

import array
from collections.abc import Mapping, Sequence, Sized
from dataclasses import dataclass, fields, replace

import numpy as np

from .stamps import seconds, to_parts

_FLOAT_FIELDS = (
    "last_valid_pose_time",
    "x",
    "y",
    "heading",
    "vx",
    "vy",
    "speed",
    "moving_direction",
)


@dataclass
class SwarmArrays:
    """Column view of one swarm state; every array has one entry per cyborg."""

    stamp: float  # s
    frame_id: str
    id: np.ndarray  # uint16
    role: np.ndarray  # uint8, swarm.Role values
    tracked: np.ndarray  # bool
    last_valid_pose_time: np.ndarray  # s
    x: np.ndarray  # m
    y: np.ndarray  # m
    heading: np.ndarray  # rad
    vx: np.ndarray  # m/s
    vy: np.ndarray  # m/s
    speed: np.ndarray  # m/s
    moving_direction: np.ndarray  # rad

    def __len__(self) -> int:
        return len(self.id)

    @property
    def positions(self) -> np.ndarray:
        """(n, 2) positions in m."""
        return np.column_stack((self.x, self.y))

    def index_of(self, cyborg_id: int) -> int | None:
        """The row of ``cyborg_id``, or None if the state has no such cyborg."""
        hits = np.flatnonzero(self.id == cyborg_id)
        return int(hits[0]) if len(hits) else None

    def rows_of(self, cyborg_ids: Sequence[int]) -> np.ndarray:
        """(k,) the (first) row of each of ``cyborg_ids``, -1 for one the state has not."""
        ids = np.asarray(cyborg_ids, dtype=np.int64)
        if len(self.id) == 0:
            return np.full(len(ids), -1)
        hits = self.id[None, :] == ids[:, None]
        return np.where(hits.any(axis=1), hits.argmax(axis=1), -1)

    @classmethod
    def empty(cls, n: int, stamp: float = 0.0, frame_id: str = "") -> SwarmArrays:
        """A state of ``n`` cyborgs, untracked, at the origin (in no named frame unless given:
        the node that publishes it names its frame)."""
        cols = {f: np.zeros(n) for f in _FLOAT_FIELDS}
        return cls(
            stamp=stamp,
            frame_id=frame_id,
            id=np.arange(n, dtype=np.uint16),
            role=np.ones(n, dtype=np.uint8),
            tracked=np.zeros(n, dtype=bool),
            **cols,
        )

    def copy(self) -> SwarmArrays:
        """A copy that shares no array with this one."""
        new = replace(self)
        for f in fields(self):
            if isinstance(value := getattr(self, f.name), np.ndarray):
                setattr(new, f.name, value.copy())
        return new


def as_array(typecode: str, values: np.ndarray) -> array.array:
    """``values`` as the ``array.array`` a message's primitive sequence field takes without
    rosidl's per-element check (typecode 'd', 'H', 'B', ...)."""
    out = array.array(typecode)
    out.frombytes(np.ascontiguousarray(values, dtype=np.dtype(typecode)).tobytes())
    return out


def equal_lengths(message: str, columns: Mapping[str, Sized]) -> int:
    """The length every column of a ``message`` has, the first one's; ValueError naming the
    columns that differ, so a malformed message is refused rather than misread."""
    first, *_ = columns
    n = len(columns[first])
    bad = [name for name, column in columns.items() if len(column) != n]
    if bad:
        raise ValueError(
            f"{message} arrays of unequal length: {first} has {n}, mismatched: {', '.join(bad)}"
        )
    return n


def fill_msg(msg, state: SwarmArrays):
    """Write ``state`` into a cyborg_msgs/SwarmState instance and return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(state.stamp)
    msg.header.frame_id = state.frame_id
    msg.id = as_array("H", state.id)
    msg.role = as_array("B", state.role)
    msg.tracked = [bool(t) for t in state.tracked]
    for name in _FLOAT_FIELDS:
        setattr(msg, name, as_array("d", getattr(state, name)))
    return msg


def from_msg(msg) -> SwarmArrays:
    """Read a cyborg_msgs/SwarmState (or anything with its fields) into arrays.

    Raises ValueError when the arrays disagree in length, so a malformed message is refused
    rather than misread.
    """
    cols = {name: np.asarray(getattr(msg, name), dtype=np.float64) for name in _FLOAT_FIELDS}
    role = np.asarray(msg.role, dtype=np.uint8)
    tracked = np.asarray(msg.tracked, dtype=bool)
    equal_lengths("SwarmState", {"id": msg.id, **cols, "role": role, "tracked": tracked})
    return SwarmArrays(
        stamp=seconds(msg.header.stamp),
        frame_id=msg.header.frame_id,
        id=np.asarray(msg.id, dtype=np.uint16),
        role=role,
        tracked=tracked,
        **cols,
    )
