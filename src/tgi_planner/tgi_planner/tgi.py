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
the guide's call at the meeting place: once the leader is inside the goal region (``goal.radius``)
round the point it announces (its plan's target, the goal: :class:`LeaderAnnouncement`), a
connected follower inside the goal area round that point (``GOAL_AREA_RADIUS``, the disc the
gathered swarm fills), or with the leader in its free range, moves freely; any other connected
follower is driven to the point by the conventional controller, the leader's own
(:class:`~tgi_planner.conventional.GoalPlanner`: straight at it, turning away when its progress
stalls), from the round it is called on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np

from cyborg_common.contract import GOAL_AREA_RADIUS, PlanMode
from cyborg_common.parameter import (
    FINITE,
    POSITIVE,
    Check,
    at_least,
    check_fields,
    fixed_changes,
    one_of,
    param,
)
from cyborg_common.plan_round import PlanRound
from cyborg_common.swarm_state import SwarmArrays

from .conventional import GoalParams, GoalPlanner
from .neighbourhood import MIN_TERM_DISTANCE, TWO_PI, sensing_groups
from .plan import Plan, steer_rows

ALGORITHM = "tgi"
COHESION = {"paper": ALGORITHM, "relay": "tgi_relay", "gather": "tgi_gather"}
"""Each ``tgi.cohesion`` rule and the algorithm name its plans carry."""


@dataclass(frozen=True)
class TGIParams:
    """The TGI rule's ranges, threshold, sectors, leader weight and gains."""

    SECTION: ClassVar[str] = "tgi."

    sensing_range: float = param("m, r_s: a follower senses cyborgs within it", POSITIVE, live=True)
    free_range: float = param(
        "m, r_free < r_s: neighbours within it count toward m_i", POSITIVE, live=True
    )
    free_threshold: int = param("M: free motion when m_i > M", at_least(0), live=True)
    sectors: int = param("s: sectors the sensing range is divided into", at_least(2), live=True)
    leader_weight: float = param(
        "followers the leader counts as in m_i and in sectors; 0 means N, the number of "
        "followers, as the paper counts it",
        Check(lambda v: v >= 1 or v == 0, ">= 1 (or 0 for N)"),
        live=True,
    )
    k_m: float = param("1/s, weight k_m of the attraction f_m = p_target - q_i", FINITE, live=True)
    k_r: float = param("m^2/s, weight k_r of the repulsion f_r (0 disables it)", FINITE, live=True)
    cohesion: str = param(
        "paper: the paper's rule; relay (our extension): free motion only while connected to "
        "the leader through the sensing graph; gather: relay, and once the leader is in the goal "
        "region round the point it announces, free motion only in the goal area round it or within "
        "r_free of the leader, the rest driven there by the leader's conventional controller",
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


def sector_preference(sectors: int) -> np.ndarray:
    """(s,) each sector's rank among tied target sectors: the least turn from the heading to its
    centre first, then the left one of an equal left and right turn."""
    centres = (np.arange(sectors) + 0.5) * (TWO_PI / sectors)
    turn = np.minimum(centres, TWO_PI - centres)  # |turn| needed to face the centre
    is_right = centres > math.pi
    rank = np.empty(sectors, dtype=int)
    rank[np.lexsort((is_right, np.round(turn, 12)))] = np.arange(sectors)
    return rank


def first_true(mask: np.ndarray) -> np.ndarray:
    """(k,) the column of each row's first true entry (0 for a row with none)."""
    return np.argmax(mask, axis=1)


class LeaderAnnouncement:
    """What the leader tells its swarm each round under ``cohesion: gather`` (its one message
    beyond the relay's): the point its plan steers it toward (m, the goal), as heard from its
    latest plan; None until it has said. Followers planned in one process share one. The goal
    region's radius is the run's ``goal.radius``, which every planner is given."""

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

    def hear_round(self, plans: PlanRound) -> None:
        """Each plan of a round on /swarm/plans (:meth:`hear`)."""
        for cyborg_id, mode, target in plans.targets():
            self.hear(cyborg_id, mode, target)


@dataclass
class RoundDecisions:
    """What one planning round decides, one row per planned follower (k of them): filled rule by
    rule, each rule deciding only the rows still ``open``."""

    m: np.ndarray  # (k,) m_i, the weighted count of the free range
    mode: np.ndarray  # (k,) PlanMode; HOLD until a rule decides
    open: np.ndarray  # (k,) bool, not yet decided
    toward: np.ndarray  # (k,) bool, decided to move toward ``target``
    target: np.ndarray  # (k, 2) m, p_target of a row moving toward it
    target_sector: np.ndarray  # (k,) the target sector, -1 for none
    target_cyborg_id: np.ndarray  # (k,) -1 for a point (the leader's last known position)

    def decide(self, rows: np.ndarray, mode: PlanMode) -> None:
        """The still open ``rows`` (bool mask) take ``mode``."""
        rows = rows & self.open
        self.mode[rows] = mode
        self.open &= ~rows

    def move_toward(
        self,
        rows: np.ndarray,
        target: np.ndarray,
        sector: np.ndarray | int,
        cyborg: np.ndarray | int,
    ) -> None:
        """The still open ``rows`` move toward ``target`` ((k, 2) or (2,) m)."""
        rows = rows & self.open
        self.toward |= rows
        self.target[rows] = np.broadcast_to(target, self.target.shape)[rows]
        self.target_sector[rows] = np.broadcast_to(sector, rows.shape)[rows]
        self.target_cyborg_id[rows] = np.broadcast_to(cyborg, rows.shape)[rows]
        self.decide(rows, PlanMode.MOVE_TOWARD_CROWD)


class TGIFollowers:
    """The TGI planners of a set of followers, planned together: each state is one round of numpy
    over the swarm (neighbourhoods, free-range counts, sector counts, target choice), the rules
    applied in the order of this module's docstring. Each follower keeps only where it last saw
    the leader (and, under the extensions, where it was last connected to it); followers planned
    in one process share the leader's ``announcement`` (gather). Under gather, ``goal`` is the
    conventional controller's parameters (the leader's), which drive a called follower."""

    def __init__(
        self,
        follower_ids: list[int],
        leader_id: int,
        params: TGIParams,
        announcement: LeaderAnnouncement | None = None,
        goal: GoalParams | None = None,
    ):
        if params.cohesion == "gather" and goal is None:
            raise ValueError("the gather rule drives called followers: it needs GoalParams")
        self.follower_ids = np.asarray(follower_ids, dtype=np.int64)
        self.leader_id = leader_id
        self.params = params
        self.algorithm = COHESION[params.cohesion]
        self.announcement = announcement or LeaderAnnouncement(leader_id)
        k = len(self.follower_ids)
        # m, the leader's position when each follower last sensed it at its last tracked
        # instant (NaN: it did not), and when its group was last connected to it (relay)
        self.last_seen_leader = np.full((k, 2), math.nan)
        self.last_connected_leader = np.full((k, 2), math.nan)
        self._sector_rank = sector_preference(params.sectors)
        self.goal = goal
        # gather: each called follower's conventional controller, made at its first call and
        # started afresh at each new call (its stall history is only of the approach)
        self._drivers: dict[int, GoalPlanner] = {}
        self._called = np.zeros(k, dtype=bool)

    def retune(self, params: TGIParams) -> None:
        """Plan with ``params`` from the next round on (what each follower remembers of the
        leader stays); the rule itself (cohesion) and the control period cannot change."""
        fixed = fixed_changes(self.params, params)
        if fixed:
            raise ValueError(f"{', '.join(fixed)} cannot change while running")
        self.params = params
        self._sector_rank = sector_preference(params.sectors)

    def plan(self, state: SwarmArrays) -> list[Plan]:
        """Each follower's plan on ``state`` (in ``follower_ids`` order): free motion, move toward
        the crowd, or hold."""
        p = self.params
        k = len(self.follower_ids)
        # gather's call of the last round; this round's is made anew (none without the leader)
        was_called, self._called = self._called, np.zeros(k, dtype=bool)
        if len(state) == 0:
            return [Plan(int(i), PlanMode.HOLD, self.algorithm) for i in self.follower_ids]
        is_follower = state.id[None, :] == self.follower_ids[:, None]  # (k, n)
        row = first_true(is_follower)  # each follower's row in the state
        planned = is_follower.any(axis=1) & state.tracked[row]
        positions = state.positions
        q = positions[row]
        offsets = positions[None, :, :] - q[:, None, :]  # (k, n, 2) m, q_j - q_i
        distances = np.hypot(offsets[..., 0], offsets[..., 1])
        sensed = state.tracked[None, :] & (distances > 0.0) & (distances <= p.sensing_range)
        sensed[np.arange(k), row] = False
        sensed &= planned[:, None]  # N_i of each planned follower
        is_leader = state.id == self.leader_id
        weight = np.where(is_leader, p.leader_weight, 1.0)
        decided = RoundDecisions(
            m=np.where(sensed & (distances <= p.free_range), weight, 0.0).sum(axis=1),
            mode=np.full(k, PlanMode.HOLD, dtype=int),
            open=planned.copy(),
            toward=np.zeros(k, dtype=bool),
            target=np.zeros((k, 2)),
            target_sector=np.full(k, -1),
            target_cyborg_id=np.full(k, -1),
        )
        leaders = np.flatnonzero(is_leader)
        leader = int(leaders[0]) if len(leaders) and state.tracked[leaders[0]] else None
        if leader is not None:
            self._remember_leader(planned, positions[leader], distances[:, leader])
        if p.cohesion != "paper" and leader is not None:  # relay, and gather, which builds on it
            connected = self._rejoin(decided, state, planned, row, q, leader)
            if p.cohesion == "gather":
                self._gather(
                    decided, connected, was_called, q, positions[leader], distances[:, leader]
                )
        decided.decide(decided.m > p.free_threshold, PlanMode.FREE_MOTION)
        if leader is None:
            self._lost_leader(decided, q)
        decided.decide(~sensed.any(axis=1), PlanMode.HOLD)  # nothing in range
        self._toward_crowd(decided, state, row, q, offsets, distances, sensed, weight)
        return self._plans(decided, state, q, offsets, distances, sensed)

    def _remember_leader(self, planned: np.ndarray, q_l: np.ndarray, to_leader: np.ndarray) -> None:
        # Only a follower that sensed the leader at its last tracked instant heads back to it.
        sensed = (to_leader > 0.0) & (to_leader <= self.params.sensing_range)
        self.last_seen_leader[planned] = np.where(sensed[planned, None], q_l, math.nan)

    def _rejoin(
        self,
        decided: RoundDecisions,
        state: SwarmArrays,
        planned: np.ndarray,
        row: np.ndarray,
        q: np.ndarray,
        leader: int,
    ) -> np.ndarray:
        """relay: a follower not connected to the leader through the sensing graph moves toward
        where the leader was when its group was last connected, until within r_free of it; the
        followers connected to the leader (returned, (k,) bool)."""
        groups = sensing_groups(state.positions, state.tracked, self.params.sensing_range)
        connected = planned & (groups[row] == groups[leader])
        self.last_connected_leader[connected] = state.positions[leader]
        point = self.last_connected_leader
        # a follower never connected (NaN) is not away: it has no point to rejoin
        away = np.hypot(*(point - q).T) > self.params.free_range
        decided.move_toward(~connected & away, point, -1, -1)
        return connected

    def _gather(
        self,
        decided: RoundDecisions,
        connected: np.ndarray,
        was_called: np.ndarray,
        q: np.ndarray,
        q_l: np.ndarray,
        to_leader: np.ndarray,
    ) -> None:
        """gather: once the leader is in the goal region round the point it announced, a
        connected follower in the goal area round it or within r_free of the leader moves
        freely, and any other connected one is called (GO_TO_GOAL, driven by its conventional
        controller; a call that did not stand last round, ``was_called``, starts it afresh)."""
        point = self.announcement.target
        if point is not None and self.goal is not None:
            region = self.goal.goal_radius
            goal = np.asarray(point)
            if np.hypot(*(q_l - goal)) <= region:
                at_meeting = (np.hypot(*(q - goal).T) <= GOAL_AREA_RADIUS) | (
                    to_leader <= self.params.free_range
                )
                decided.decide(connected & at_meeting, PlanMode.FREE_MOTION)
                self._called = connected & decided.open
                decided.decide(self._called, PlanMode.GO_TO_GOAL)
                for k in np.flatnonzero(self._called).tolist():
                    driver = self._drivers.get(k)
                    if driver is None:  # the k-th follower's first call: its own controller
                        cyborg = int(self.follower_ids[k])
                        self._drivers[k] = GoalPlanner(cyborg, self.goal, point, self.algorithm)
                    elif not was_called[k] or tuple(driver.goal) != point:  # a new call
                        driver.set_goal(point)

    def _lost_leader(self, decided: RoundDecisions, q: np.ndarray) -> None:
        """The leader untracked: a follower that sensed it at its last tracked instant moves
        toward that position, and holds once within r_free of it."""
        point = self.last_seen_leader
        seen = ~np.isnan(point[:, 0])
        near = np.hypot(*(point - q).T) <= self.params.free_range
        decided.decide(seen & near, PlanMode.HOLD)
        decided.move_toward(seen, point, -1, -1)

    def _toward_crowd(
        self,
        decided: RoundDecisions,
        state: SwarmArrays,
        row: np.ndarray,
        q: np.ndarray,
        offsets: np.ndarray,
        distances: np.ndarray,
        sensed: np.ndarray,
        weight: np.ndarray,
    ) -> None:
        """MTC: the target sector is the best weighted count of the sensing range's sectors (ties:
        :func:`sector_preference`); the target cyborg is the leader when it is in it, else the
        member nearest the members' centroid (ties to the one nearer to i, then the lower id, so
        that rounding cannot flip the choice from tick to tick)."""
        p = self.params
        rows = decided.open
        if not rows.any():
            return
        heading = state.heading[row][:, None]
        bearings = np.mod(np.arctan2(offsets[..., 1], offsets[..., 0]) - heading, TWO_PI)
        sector = np.minimum((bearings * (p.sectors / TWO_PI)).astype(int), p.sectors - 1)
        k = np.arange(len(row))
        bins = (k[:, None] * p.sectors + sector)[sensed]  # each neighbour's (follower, sector)
        weights = np.broadcast_to(weight, sensed.shape)[sensed]
        scores = np.bincount(bins, weights, minlength=len(row) * p.sectors).reshape(-1, p.sectors)
        best = scores >= scores.max(axis=1, keepdims=True) - 1e-9
        chosen = np.argmin(np.where(best, self._sector_rank, p.sectors), axis=1)
        members = sensed & (sector == chosen[:, None])
        leader_member = members & (state.id == self.leader_id)
        count = np.maximum(members.sum(axis=1), 1)[:, None]
        centroid = np.where(members[..., None], offsets, 0.0).sum(axis=1) / count
        to_centroid = np.round(np.hypot(*(offsets - centroid[:, None, :]).transpose(2, 0, 1)), 9)
        nearest = members & (
            to_centroid == np.where(members, to_centroid, np.inf).min(axis=1)[:, None]
        )
        near_i = np.round(distances, 9)
        nearest &= near_i == np.where(nearest, near_i, np.inf).min(axis=1)[:, None]
        ids = state.id.astype(np.int64)
        nearest &= ids == np.where(nearest, ids, np.iinfo(np.int64).max).min(axis=1)[:, None]
        target = np.where(leader_member.any(axis=1), first_true(leader_member), first_true(nearest))
        decided.move_toward(rows, q + offsets[k, target], chosen, ids[target])

    def _plans(
        self,
        decided: RoundDecisions,
        state: SwarmArrays,
        q: np.ndarray,
        offsets: np.ndarray,
        distances: np.ndarray,
        sensed: np.ndarray,
    ) -> list[Plan]:
        """The round's plans; V_des = k_m f_m + k_r f_r for those moving toward a target, with
        f_r = -sum_j (q_j - q_i) / |q_j - q_i|^2 over N_i (distances below 1 mm count as 1 mm);
        a called follower's (gather) from its conventional controller."""
        p = self.params
        f_m = p.k_m * (decided.target - q)
        d = np.maximum(distances, MIN_TERM_DISTANCE)
        f_r = -np.where(sensed[..., None], offsets / (d**2)[..., None], 0.0).sum(axis=1)
        v_des = f_m + p.k_r * f_r
        toward = np.flatnonzero(decided.toward & ~self._called)
        steered = iter(
            steer_rows(
                self.follower_ids[toward].tolist(),
                PlanMode.MOVE_TOWARD_CROWD,
                self.algorithm,
                q[toward],
                v_des[toward],
                p.dt,
                decided.m[toward].tolist(),
                target_sector=decided.target_sector[toward].tolist(),
                target_cyborg_id=decided.target_cyborg_id[toward].tolist(),
                target_position=list(map(tuple, decided.target[toward].tolist())),
                attraction=list(map(tuple, f_m[toward].tolist())),
            )
        )
        plans = []
        for k, cyborg_id in enumerate(self.follower_ids.tolist()):
            m_i = float(decided.m[k])
            if self._called[k]:
                driven = self._drivers[k].plan(state)
                plans.append(replace(driven, weighted_neighbour_count=m_i))
            elif decided.toward[k]:
                plans.append(next(steered))
            else:
                mode = PlanMode(int(decided.mode[k]))
                plans.append(Plan(cyborg_id, mode, self.algorithm, weighted_neighbour_count=m_i))
        return plans
