"""Hand-made swarm states for unit tests."""

from __future__ import annotations

import numpy as np

from cyborg_common.swarm_state import SwarmArrays


def swarm(cyborgs: list[tuple], stamp: float = 0.0, leader_id: int = 0) -> SwarmArrays:
    """``cyborgs``: (id, x, y[, heading[, tracked[, vx, vy]]]) per cyborg."""
    s = SwarmArrays.empty(len(cyborgs), stamp=stamp)
    for k, c in enumerate(cyborgs):
        cid, x, y = c[:3]
        s.id[k], s.x[k], s.y[k] = cid, x, y
        s.heading[k] = c[3] if len(c) > 3 else 0.0
        s.tracked[k] = c[4] if len(c) > 4 else True
        s.vx[k], s.vy[k] = (c[5], c[6]) if len(c) > 6 else (0.0, 0.0)
        s.role[k] = 0 if cid == leader_id else 1
    s.speed[:] = np.hypot(s.vx, s.vy)
    s.moving_direction[:] = np.where(s.speed > 0, np.arctan2(s.vy, s.vx), s.heading)
    s.last_valid_pose_time[:] = stamp
    return s
