"""BOIDS (Reynolds 1987) with leader following, the baseline of the entanglement comparison.

Within its sensing range r_s a follower is steered by the weighted sum of unit vectors:

- separation: away from neighbours closer than ``separation_range``, each weighted 1/d
  (direction of -sum (q_j - q_i) / d^2); this acts exactly on close pairs, as the paper's BOIDS
  did, which is what stimulates insects that are already touching;
- alignment: along the neighbours' mean velocity;
- cohesion: toward the neighbours' centroid;
- leader following: toward the leader when it is sensed.

Weights default to the common steering-behaviour values (separation 1.5, alignment 1.0,
cohesion 1.0) with leader following 1.0. There is no free motion: any neighbour in range means
a desired motion (mode FLOCK); no neighbour means HOLD.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.parameter import NON_NEGATIVE, POSITIVE, check_fields, param
from cyborg_common.swarm_state import SwarmArrays

from .neighbourhood import MIN_TERM_DISTANCE, sense
from .plan import Plan, steer

ALGORITHM = "boids"


@dataclass(frozen=True)
class BoidsParams:
    """The BOIDS baseline's ranges and weights."""

    SECTION: ClassVar[str] = "boids."

    sensing_range: float = param("m, neighbours within it steer a BOIDS follower", POSITIVE)
    separation_range: float = param(
        "m, neighbours closer than this push apart (< sensing_range)", POSITIVE
    )
    w_separation: float = param("weight of separation", NON_NEGATIVE)
    w_alignment: float = param("weight of alignment", NON_NEGATIVE)
    w_cohesion: float = param("weight of cohesion", NON_NEGATIVE)
    w_leader: float = param("weight of leader following", NON_NEGATIVE)
    speed: float = param("m/s, |V_des| of one unit-weight steering vector", POSITIVE)
    dt: float  # s, q_des = q_i + V_des dt: one control period

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.separation_range < self.sensing_range:
            raise ValueError("parameter 'boids.separation_range' must be < boids.sensing_range")
        if not self.dt > 0:
            raise ValueError(f"the control period dt must be > 0 s, got {self.dt}")


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    return v / n if n > 1e-12 else np.zeros(2)


class BoidsFollower:
    """One follower under BOIDS: separation, alignment, cohesion and leader following."""

    def __init__(self, cyborg_id: int, leader_id: int, params: BoidsParams):
        self.cyborg_id = cyborg_id
        self.leader_id = leader_id
        self.params = params

    def plan(self, state: SwarmArrays) -> Plan:
        """This follower's plan on ``state``."""
        p = self.params
        i = state.index_of(self.cyborg_id)
        if i is None or not state.tracked[i]:
            return Plan(self.cyborg_id, PlanMode.HOLD, ALGORITHM)
        n_i = sense(state, i, p.sensing_range, self.leader_id)
        if len(n_i) == 0:
            return Plan(self.cyborg_id, PlanMode.HOLD, ALGORITHM)
        q_i = state.positions[i]
        close = n_i.within(p.separation_range)
        d = np.maximum(close.distances, MIN_TERM_DISTANCE)
        separation = (
            _unit(-np.sum(close.offsets / (d**2)[:, None], axis=0)) if len(close) else np.zeros(2)
        )
        alignment = _unit(np.array([state.vx[n_i.rows].mean(), state.vy[n_i.rows].mean()]))
        centroid = n_i.offsets.mean(axis=0)
        cohesion = _unit(centroid)
        leader = n_i.offsets[n_i.is_leader]
        following = _unit(leader[0]) if len(leader) else np.zeros(2)
        v_des = p.speed * (
            p.w_separation * separation
            + p.w_alignment * alignment
            + p.w_cohesion * cohesion
            + p.w_leader * following
        )
        target = q_i + (leader[0] if len(leader) else centroid)
        return steer(
            self.cyborg_id,
            PlanMode.FLOCK,
            ALGORITHM,
            q_i,
            v_des,
            p.dt,
            weighted_neighbour_count=float(len(n_i)),
            target_cyborg_id=self.leader_id if len(leader) else -1,
            target_position=(float(target[0]), float(target[1])),
        )
