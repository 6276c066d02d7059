"""When a trial is over because the swarm has arrived (pure): one rule for the monitor of a
graph run and for the headless batch.

The paper's trials ran until the swarm reached the goal area (its Fig. 3b-d show the final
positions: the swarm gathered round the leader at the goal). Here that is: the leader inside the
goal region (``goal.radius``) and 90 % of the swarm within ``GOAL_AREA_RADIUS`` (0.6 m, its
reason: :mod:`cyborg_common.contract`) of the goal point; asking the whole crowd into the 0.4 m
region would keep trials running long after the swarm has gathered.
"""

from __future__ import annotations

import numpy as np

from cyborg_common.contract import GOAL_AREA_RADIUS

__all__ = [
    "ARRIVED_FRACTION",
    "arrived",
    "enough_in_area",
    "in_goal",
    "in_goal_area",
]

ARRIVED_FRACTION = 0.9
"""Share of the swarm that must be in the goal area, with the leader in the goal region, for the
swarm to have arrived."""


def _distance(x: np.ndarray, y: np.ndarray, goal: tuple[float, float, float]) -> np.ndarray:
    return np.hypot(np.asarray(x) - goal[0], np.asarray(y) - goal[1])


def in_goal(x: np.ndarray, y: np.ndarray, goal: tuple[float, float, float]) -> np.ndarray:
    """Which positions (m) lie in the goal region ``(x m, y m, radius m)``."""
    return _distance(x, y, goal) <= goal[2]


def in_goal_area(x: np.ndarray, y: np.ndarray, goal: tuple[float, float, float]) -> np.ndarray:
    """Which positions (m) lie within :data:`GOAL_AREA_RADIUS` of the goal point."""
    return _distance(x, y, goal) <= GOAL_AREA_RADIUS


def enough_in_area(share, fraction: float = ARRIVED_FRACTION):
    """Whether a share of the swarm in the goal area (a number or an array of them) is enough."""
    return share >= fraction - 1e-9


def arrived(
    x: np.ndarray,
    y: np.ndarray,
    goal: tuple[float, float, float],
    leader: np.ndarray,
    fraction: float = ARRIVED_FRACTION,
) -> bool:
    """The leader (``leader``: a mask of the swarm) in the goal region and ``fraction`` of the
    swarm in the goal area."""
    area = in_goal_area(x, y, goal)
    return bool(
        len(area) > 0
        and np.any(in_goal(x, y, goal) & np.asarray(leader, bool))
        and enough_in_area(area.mean(), fraction)
    )
