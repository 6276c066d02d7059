"""When a trial is over because the swarm has arrived (pure): one rule for the monitor of a
graph run and for the headless batch.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ARRIVED_FRACTION", "arrived", "in_goal"]

ARRIVED_FRACTION = 0.9
"""Share of the swarm that must be in the goal region, with the leader, for the swarm to have
arrived."""


def in_goal(x: np.ndarray, y: np.ndarray, goal: tuple[float, float, float]) -> np.ndarray:
    """Which positions (m) lie in the goal region ``(x m, y m, radius m)``."""
    gx, gy, radius = goal
    return np.hypot(np.asarray(x) - gx, np.asarray(y) - gy) <= radius


def arrived(inside: np.ndarray, leader: np.ndarray, fraction: float = ARRIVED_FRACTION) -> bool:
    """The leader (``leader``: a mask of the swarm) and ``fraction`` of the swarm are inside."""
    inside = np.asarray(inside, bool)
    return bool(
        len(inside) > 0 and np.any(inside & np.asarray(leader, bool)) and inside.mean() >= fraction
    )
