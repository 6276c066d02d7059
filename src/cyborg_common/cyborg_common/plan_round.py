"""cyborg_msgs/PlanRound to and from numpy arrays, without rclpy: a planner's round of plans on
one swarm state, one entry per cyborg (as :mod:`cyborg_common.swarm_state` is for the state).

The planners fill it from their plans (``tgi_planner.plan.round_of``), the tracker and the
live view read it (``stim_tracker.tracker.plan_inputs``); both ends, in the nodes and in the
headless batch, go through this one mapping.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from .stamps import seconds, to_parts
from .swarm_state import as_array, equal_lengths

__all__ = ["PlanRound", "fill_msg", "from_msg"]

# field -> (array typecode on the message, numpy dtype in PlanRound)
_COLUMNS = {
    "cyborg_id": ("H", np.uint16),
    "mode": ("B", np.uint8),
    "weighted_neighbour_count": ("f", np.float32),
    "target_sector": ("h", np.int16),
    "target_cyborg_id": ("i", np.int32),
    "target_x": ("d", np.float64),
    "target_y": ("d", np.float64),
    "desired_orientation": ("d", np.float64),
    "desired_x": ("d", np.float64),
    "desired_y": ("d", np.float64),
    "desired_vx": ("d", np.float64),
    "desired_vy": ("d", np.float64),
}


@dataclass
class PlanRound:
    """Column view of one planning round; every array has one entry per planned cyborg."""

    stamp: float  # s: the stamp of the swarm state it was planned on
    frame_id: str
    algorithm: str
    cyborg_id: np.ndarray  # uint16
    mode: np.ndarray  # uint8, contract.PlanMode values
    weighted_neighbour_count: np.ndarray  # m_i
    target_sector: np.ndarray  # -1 when none
    target_cyborg_id: np.ndarray  # -1 when none
    target_x: np.ndarray  # m, 0 when there is no target
    target_y: np.ndarray  # m
    desired_orientation: np.ndarray  # rad, 0 without desired motion
    desired_x: np.ndarray  # m, q_des
    desired_y: np.ndarray  # m
    desired_vx: np.ndarray  # m/s, V_des
    desired_vy: np.ndarray  # m/s

    def __len__(self) -> int:
        return len(self.cyborg_id)

    def targets(self) -> list[tuple[int, int, tuple[float, float]]]:
        """Each plan's cyborg, mode and target (m), in the round's order."""
        return [
            (int(cid), int(mode), (float(x), float(y)))
            for cid, mode, x, y in zip(
                self.cyborg_id, self.mode, self.target_x, self.target_y, strict=True
            )
        ]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, PlanRound):
            return NotImplemented
        return all(
            np.array_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self)
        )


def fill_msg(msg, plans: PlanRound):
    """Write ``plans`` into a cyborg_msgs/PlanRound instance and return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = to_parts(plans.stamp)
    msg.header.frame_id = plans.frame_id
    msg.algorithm = plans.algorithm
    for name, (typecode, _) in _COLUMNS.items():
        setattr(msg, name, as_array(typecode, getattr(plans, name)))
    return msg


def from_msg(msg) -> PlanRound:
    """Read a cyborg_msgs/PlanRound (or anything with its fields) into arrays.

    Raises ValueError when the arrays disagree in length, so a malformed round is refused rather
    than misread.
    """
    columns = {name: np.asarray(getattr(msg, name), dtype) for name, (_, dtype) in _COLUMNS.items()}
    equal_lengths("PlanRound", columns)
    return PlanRound(seconds(msg.header.stamp), msg.header.frame_id, msg.algorithm, **columns)
