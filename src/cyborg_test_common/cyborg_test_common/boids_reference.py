"""The per-follower BOIDS rule the planners ran until the round was compiled (one follower at a
time, its neighbourhood sensed on its own, in numpy), kept as the oracle that
src/tgi_planner/test/test_boids_round.py holds :class:`tgi_planner.boids.BoidsFollowers` to: the
same states in, the same plans out, to the bit."""

from __future__ import annotations

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.swarm_state import SwarmArrays
from cyborg_test_common.neighbourhood_reference import Neighbourhood, sense
from tgi_planner.boids import ALGORITHM, BoidsParams
from tgi_planner.neighbourhood import MIN_TERM_DISTANCE
from tgi_planner.plan import Plan, steer


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    return v / n if n > 1e-12 else np.zeros(2)


class BoidsFollower:
    """One follower under BOIDS, in numpy (the oracle)."""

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
        if len(close) and p.w_separation > 0:
            d = np.maximum(close.distances, MIN_TERM_DISTANCE)
            away = _unit(-np.sum(close.offsets / (d**2)[:, None], axis=0))
            if np.any(away):
                return self._flock(
                    q_i, p.speed * p.w_separation * away, q_i + p.sensing_range * away, n_i, -1
                )
        alignment = _unit(np.array([state.vx[n_i.rows].mean(), state.vy[n_i.rows].mean()]))
        centroid = n_i.offsets.mean(axis=0)
        cohesion = _unit(centroid)
        leader = n_i.offsets[n_i.is_leader]
        following = _unit(leader[0]) if len(leader) else np.zeros(2)
        v_des = p.speed * (
            p.w_alignment * alignment + p.w_cohesion * cohesion + p.w_leader * following
        )
        target = q_i + (leader[0] if len(leader) else centroid)
        return self._flock(q_i, v_des, target, n_i, self.leader_id if len(leader) else -1)

    def _flock(
        self,
        q_i: np.ndarray,
        v_des: np.ndarray,
        target: np.ndarray,
        n_i: Neighbourhood,
        target_id: int,
    ) -> Plan:
        return steer(
            self.cyborg_id,
            PlanMode.FLOCK,
            ALGORITHM,
            q_i,
            v_des,
            self.params.dt,
            weighted_neighbour_count=float(len(n_i)),
            target_cyborg_id=target_id,
            target_position=(float(target[0]), float(target[1])),
        )
