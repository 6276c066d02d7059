"""The Tour Group Inspired (TGI) rule for one follower (paper, Methods, "Control algorithm design").

Each control tick, follower i:

1. Senses N_i, the tracked cyborgs within its sensing range r_s, and M_i, those within its free
   range r_free < r_s (:mod:`tgi_planner.neighbourhood`).
2. Counts m_i = |M_i|, the leader weighing ``leader_weight`` followers.
3. FM rule: if m_i > M, free motion: no desired motion, so no stimulus.
4. MTC rule otherwise: the sensing range is split into s equal sectors by each neighbour's
   bearing from i; each sector scores its followers plus ``leader_weight`` for the leader; the
   target sector is the best score; the target cyborg is a cyborg in it. Then
   f_m = p_target - q_i, f_r = -sum_j (q_j - q_i) / |q_j - q_i|^2 over N_i,
   V_des = k_m f_m + k_r f_r, q_des = q_i + V_des dt, o_des = V_des / |V_des|.

Choices the paper leaves open, and what is done here:

- m_i > M (Methods) decides FM; the Results text and the authors' TGI.m use m_i >= M. With the
  default M = 5 this means 6 neighbours are needed for free motion; M = 4 gives TGI.m's rule.
- The leader's weight in m_i is "higher than a follower's"; the sector count counts it as N
  (the number of followers). Both use ``leader_weight`` (default N), so a follower with the
  leader in its free range moves freely, as the Results put it ("when the leader is visible").
- Sectors are laid out from the follower's own heading (sector k covers relative bearings
  [k, k+1) * 2 pi / s, counter-clockwise), as a body-mounted sensor would see them. This keeps
  the rule invariant to rotating the whole swarm.
- Ties between sectors go to the one whose centre needs the least turn from the heading (fewest
  steering pulses), then to the left one.
- Target cyborg: the leader when it is in the target sector; otherwise the member of that
  sector nearest to the members' centroid (a representative of the crowd, stable tick to tick;
  ties to the member nearer to i, then the lower id).
- Lost leader: when the leader is untracked and this follower had it within r_s at its last
  tracked instant, MTC targets that last known position (target_cyborg_id -1) until the follower
  is within r_free of it, then it holds. The FM rule still applies first.
- Nothing in range (and no leader to return to): HOLD, no stimulus.
- Untracked follower: HOLD (its own position is stale).
- V_des that vanishes (repulsion cancelling attraction): HOLD, there is no direction.

Our extension, off in the paper profile (``tgi.cohesion: relay``, the algorithm ``tgi_relay``;
its reason and cost: this package's README): a follower keeps free motion only while it is
connected to the leader through the sensing graph (the leader within its sensing range, or a
neighbour within it that is connected). One that is not, while the leader is tracked, is moved
toward where the leader was when its group was last connected, as the lost-leader rule moves
it; once within r_free of that point the paper's rule applies again.

A second extension, ``tgi.cohesion: gather`` (the algorithm ``tgi_gather``), is the relay plus
the guide's call at the destination: once the leader is within r_free of the point it announces
(its plan's target, the goal: :class:`LeaderAnnouncement`), a connected follower keeps free
motion only with the leader in its free range, and one farther than r_free from the leader is
moved toward it (target cyborg: the leader).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.parameter import (
    FINITE,
    POSITIVE,
    Check,
    at_least,
    check_fields,
    one_of,
    param,
)
from cyborg_common.swarm_state import SwarmArrays

from .neighbourhood import MIN_TERM_DISTANCE, TWO_PI, Neighbourhood, SensingGraph, sense
from .plan import Plan, steer

ALGORITHM = "tgi"
COHESION = {"paper": ALGORITHM, "relay": "tgi_relay", "gather": "tgi_gather"}
"""Each ``tgi.cohesion`` rule and the algorithm name its plans carry."""


@dataclass(frozen=True)
class TGIParams:
    """The TGI rule's ranges, threshold, sectors, leader weight and gains."""

    SECTION: ClassVar[str] = "tgi."

    sensing_range: float = param("m, r_s: a follower senses cyborgs within it", POSITIVE)
    free_range: float = param("m, r_free < r_s: neighbours within it count toward m_i", POSITIVE)
    free_threshold: int = param("M: free motion when m_i > M", at_least(0))
    sectors: int = param("s: sectors the sensing range is divided into", at_least(2))
    leader_weight: float = param(
        "followers the leader counts as in m_i and in sectors; 0 means N, the number of "
        "followers, as the paper counts it",
        Check(lambda v: v >= 1, ">= 1 (or 0 for N)"),
    )
    k_m: float = param("1/s, weight k_m of the attraction f_m = p_target - q_i", FINITE)
    k_r: float = param("m^2/s, weight k_r of the repulsion f_r (0 disables it)", FINITE)
    cohesion: str = param(
        "paper: the paper's rule; relay (our extension): free motion only while connected to "
        "the leader through the sensing graph; gather: relay, and once the leader is at the "
        "point it announces, free motion only within r_free of the leader",
        one_of(*COHESION),
    )
    dt: float = field(kw_only=True)  # s, q_des = q_i + V_des dt: one control period

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.free_range < self.sensing_range:
            raise ValueError(
                f"parameter 'tgi.free_range' = {self.free_range!r} is invalid: must be < "
                "tgi.sensing_range "
                f"({self.sensing_range:g} m)"
            )
        if not self.dt > 0:
            raise ValueError(f"the control period dt must be > 0 s, got {self.dt}")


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


class LeaderAnnouncement:
    """What the leader tells its swarm each round under ``cohesion: gather`` (its one message
    beyond the relay's): the point its plan steers it toward (m, the goal), as heard from its
    latest plan; None until it has said. Followers planned in one process share one."""

    def __init__(self, leader_id: int):
        self.leader_id = leader_id
        self.target: tuple[float, float] | None = None

    def hear(self, cyborg_id: int, mode: int, target: tuple[float, float]) -> None:
        """A plan of ``cyborg_id`` in ``mode`` toward ``target`` (m): kept if it is the leader
        steering to its goal (GO_TO_GOAL) toward a finite point; any other plan says nothing
        (a HOLD's target may be none, which a message carries as the origin)."""
        leader_steering = cyborg_id == self.leader_id and mode == PlanMode.GO_TO_GOAL
        if leader_steering and all(map(math.isfinite, target)):
            self.target = (float(target[0]), float(target[1]))


class TGIFollower:
    """The TGI planner of one follower; keeps only where it last saw the leader. Followers
    planned in one process may share their ``sensing_graph`` (relay: one flood per state) and
    the leader's ``announcement`` (gather)."""

    def __init__(
        self,
        cyborg_id: int,
        leader_id: int,
        params: TGIParams,
        sensing_graph: SensingGraph | None = None,
        announcement: LeaderAnnouncement | None = None,
    ):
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
        self.announcement = announcement or LeaderAnnouncement(leader_id)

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
        if p.cohesion != "paper":  # relay, and gather, which builds on it
            rejoin = self._rejoin(state, i, q_i)
            if rejoin is not None:
                return self._toward(q_i, rejoin, n_i, m_i, sector=-1, target_id=-1)
        if p.cohesion == "gather":
            guide = self._gather(state, i, q_i)
            if guide is not None:
                return self._toward(q_i, guide, n_i, m_i, sector=-1, target_id=self.leader_id)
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

    def _gather(self, state: SwarmArrays, i: int, q_i: np.ndarray) -> np.ndarray | None:
        """gather: the leader's position (m) to be moved toward, once the leader is within
        r_free of the point it announced and this follower, connected to it, is farther than
        r_free from it; else None (the rules before apply)."""
        li = state.index_of(self.leader_id)
        target = self.announcement.target
        if li is None or not state.tracked[li] or target is None:
            return None
        q_l = state.positions[li]
        r_free = self.params.free_range
        at_target = np.hypot(*(q_l - np.asarray(target))) <= r_free
        groups = self.sensing_graph.groups(state)
        if at_target and groups[i] == groups[li] and np.hypot(*(q_l - q_i)) > r_free:
            return q_l
        return None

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
