"""The per-follower TGI rule the planners ran until the round was vectorised (one follower at a
time, its neighbourhood sensed on its own, the sensing graph shared by object identity), kept as
the oracle that src/tgi_planner/test/test_tgi_round.py holds :class:`tgi_planner.tgi.TGIFollowers`
to: the same states in, the same plans out. It holds the paper's rule and the relay; the gather
rule was written on the round alone (its tests: src/tgi_planner/test/test_tgi.py)."""

from __future__ import annotations

import math

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.swarm_state import SwarmArrays
from cyborg_test_common.neighbourhood_reference import Neighbourhood, sense
from tgi_planner.neighbourhood import MIN_TERM_DISTANCE, TWO_PI, sensing_groups
from tgi_planner.plan import Plan, steer
from tgi_planner.tgi import COHESION, TGIParams


class SensingGraph:
    """The sensing graph's groups of the state being planned on, worked out once for all the
    followers that ask about it (a state is taken as new when it is another object)."""

    def __init__(self, sensing_range: float):
        self.sensing_range = sensing_range  # m
        self._state: SwarmArrays | None = None
        self._groups = np.empty(0, dtype=int)

    def groups(self, state: SwarmArrays) -> np.ndarray:
        """(n,) each cyborg's group in ``state``, -1 for an untracked one."""
        if state is not self._state:
            self._state = state
            self._groups = sensing_groups(state.positions, state.tracked, self.sensing_range)
        return self._groups


def weighted_count(neighbours: Neighbourhood, leader_weight: float) -> float:
    """Followers count 1, the leader ``leader_weight``."""
    return float(np.sum(np.where(neighbours.is_leader, leader_weight, 1.0)))


def sector_of(relative_bearings: np.ndarray, sectors: int) -> np.ndarray:
    """Sector index of each relative bearing in [0, 2 pi)."""
    return np.minimum((relative_bearings * (sectors / TWO_PI)).astype(int), sectors - 1)


def target_sector(sector_index: np.ndarray, weights: np.ndarray, sectors: int) -> int:
    """The sector with the largest weighted count; ties to the least turn, then to the left."""
    scores = np.bincount(sector_index, weights=weights, minlength=sectors)
    best = np.flatnonzero(scores >= scores.max() - 1e-9)
    centres = (best + 0.5) * (TWO_PI / sectors)
    turn = np.minimum(centres, TWO_PI - centres)  # |turn| needed to face the centre
    is_right = centres > math.pi  # an equal right turn ranks after the left one
    return int(best[np.lexsort((is_right, np.round(turn, 12)))[0]])


def target_cyborg(members: Neighbourhood) -> int:
    """Index into ``members``: the leader if present, else the one nearest the members' centroid.

    Ties (two members are always equidistant from their midpoint) go to the one nearer to i,
    then to the lower id, so that rounding cannot flip the choice from tick to tick.
    """
    leaders = np.flatnonzero(members.is_leader)
    if len(leaders):
        return int(leaders[0])
    centroid = members.offsets.mean(axis=0)
    to_centroid = np.round(np.hypot(*(members.offsets - centroid).T), 9)
    return int(np.lexsort((members.ids, np.round(members.distances, 9), to_centroid))[0])


def repulsion(neighbours: Neighbourhood) -> np.ndarray:
    """f_r = -sum_j (q_j - q_i) / |q_j - q_i|^2 over N_i (1/m); distances below 1 mm count as 1
    mm."""
    if len(neighbours) == 0:
        return np.zeros(2)
    d = np.maximum(neighbours.distances, MIN_TERM_DISTANCE)
    return -np.sum(neighbours.offsets / (d**2)[:, None], axis=0)


class TGIFollower:
    """The TGI planner of one follower (cohesion paper or relay); keeps only where it last saw
    the leader. Followers planned in one process may share their ``sensing_graph`` (relay: one
    flood per state)."""

    def __init__(
        self,
        cyborg_id: int,
        leader_id: int,
        params: TGIParams,
        sensing_graph: SensingGraph | None = None,
    ):
        assert params.cohesion in ("paper", "relay"), "the reference holds paper TGI and relay"
        self.cyborg_id = cyborg_id
        self.leader_id = leader_id
        self.params = params
        self.last_seen_leader: tuple[float, float] | None = (
            None  # m, leader's position when last sensed
        )
        # m, the leader's position when this follower's group was last connected to it (relay)
        self.last_connected_leader: tuple[float, float] | None = None
        self.algorithm = COHESION[params.cohesion]
        self.sensing_graph = sensing_graph or SensingGraph(params.sensing_range)

    def plan(self, state: SwarmArrays) -> Plan:
        """This follower's plan on ``state``: free motion, move toward the crowd, or hold."""
        p = self.params
        i = state.index_of(self.cyborg_id)
        if i is None or not state.tracked[i]:
            return Plan(self.cyborg_id, PlanMode.HOLD, self.algorithm)
        q_i = state.positions[i]
        n_i = sense(state, i, p.sensing_range, self.leader_id)
        self._remember_leader(state, q_i)

        m_i = weighted_count(n_i.within(p.free_range), p.leader_weight)
        if p.cohesion == "relay":
            rejoin = self._rejoin(state, i, q_i)
            if rejoin is not None:
                return self._toward(q_i, rejoin, n_i, m_i, sector=-1, target_id=-1)
        if m_i > p.free_threshold:
            return Plan(
                self.cyborg_id, PlanMode.FREE_MOTION, self.algorithm, weighted_neighbour_count=m_i
            )

        leader_lost = self._leader_untracked(state)
        if leader_lost and self.last_seen_leader is not None:
            target = np.asarray(self.last_seen_leader)
            if np.hypot(*(target - q_i)) <= p.free_range:
                return Plan(
                    self.cyborg_id, PlanMode.HOLD, self.algorithm, weighted_neighbour_count=m_i
                )
            return self._toward(q_i, target, n_i, m_i, sector=-1, target_id=-1)

        if len(n_i) == 0:
            return Plan(self.cyborg_id, PlanMode.HOLD, self.algorithm, weighted_neighbour_count=m_i)
        sectors = sector_of(n_i.relative_bearings(state.heading[i]), p.sectors)
        weights = np.where(n_i.is_leader, p.leader_weight, 1.0)
        k = target_sector(sectors, weights, p.sectors)
        members = n_i.subset(sectors == k)
        t = target_cyborg(members)
        return self._toward(
            q_i, q_i + members.offsets[t], n_i, m_i, sector=k, target_id=int(members.ids[t])
        )

    def _toward(
        self,
        q_i: np.ndarray,
        target: np.ndarray,
        n_i: Neighbourhood,
        m_i: float,
        sector: int,
        target_id: int,
    ) -> Plan:
        p = self.params
        f_m = p.k_m * (target - q_i)
        v_des = f_m + p.k_r * repulsion(n_i)
        return steer(
            self.cyborg_id,
            PlanMode.MOVE_TOWARD_CROWD,
            self.algorithm,
            q_i,
            v_des,
            p.dt,
            weighted_neighbour_count=m_i,
            target_sector=sector,
            target_cyborg_id=target_id,
            target_position=(float(target[0]), float(target[1])),
            attraction=(float(f_m[0]), float(f_m[1])),
        )

    def _rejoin(self, state: SwarmArrays, i: int, q_i: np.ndarray) -> np.ndarray | None:
        """relay: where to go to rejoin the leader (m), or None while connected to it, while
        it is untracked (the paper's lost-leader rule), or once within r_free of that point."""
        li = state.index_of(self.leader_id)
        if li is None or not state.tracked[li]:
            return None
        groups = self.sensing_graph.groups(state)
        if groups[i] == groups[li]:
            q_l = state.positions[li]
            self.last_connected_leader = (float(q_l[0]), float(q_l[1]))
            return None
        if self.last_connected_leader is None:
            return None
        target = np.asarray(self.last_connected_leader)
        return target if np.hypot(*(target - q_i)) > self.params.free_range else None

    def _leader_untracked(self, state: SwarmArrays) -> bool:
        li = state.index_of(self.leader_id)
        return li is None or not bool(state.tracked[li])

    def _remember_leader(self, state: SwarmArrays, q_i: np.ndarray) -> None:
        li = state.index_of(self.leader_id)
        if li is None or not state.tracked[li]:
            return
        q_l = state.positions[li]
        # Only a follower that sensed the leader at its last tracked instant heads back to it.
        sensed = 0 < np.hypot(*(q_l - q_i)) <= self.params.sensing_range
        self.last_seen_leader = (float(q_l[0]), float(q_l[1])) if sensed else None
