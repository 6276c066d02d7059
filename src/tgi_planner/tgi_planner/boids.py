"""BOIDS (Reynolds 1987) with leader following, the baseline of the entanglement comparison.

Within its sensing range r_s a follower with a neighbour closer than ``separation_range`` is
separated: the paper's BOIDS "applied [separation] to stimulate the cyborgs to move away from
each other", so separation alone decides its motion, away from its close neighbours (the
direction of -sum (q_j - q_i) / d^2 over them), toward the point at the edge of its sensing
range in that direction. The tracker's acceleration is proportional to the distance to the
target, so a slow separating follower gets a strong accelerate pulse, as the paper's close
BOIDS cyborgs got "intensive stimulation" (Fig. 4d); a target one separation range away asked
for 0.3 V, under the lowest amplitude the tracker sends. Otherwise it is steered by the
weighted sum of unit vectors:

- alignment: along the neighbours' mean velocity;
- cohesion: toward the neighbours' centroid;
- leader following: toward the leader when it is sensed.

Weights default to the common steering-behaviour values (alignment 1.0, cohesion 1.0) with
leader following 1.0; ``w_separation`` scales |V_des| while separating. Summing separation
with the others instead (the common steering form) can leave a touching pair steered toward
the crowd, not apart. There is no free motion: any neighbour in range means a desired motion
(mode FLOCK); no neighbour means HOLD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numba
import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.parameter import NON_NEGATIVE, POSITIVE, check_fields, param
from cyborg_common.swarm_state import SwarmArrays

from .neighbourhood import MIN_TERM_DISTANCE
from .plan import Plan, steer_rows

ALGORITHM = "boids"


@dataclass(frozen=True)
class BoidsParams:
    """The BOIDS baseline's ranges and weights."""

    SECTION: ClassVar[str] = "boids."

    sensing_range: float = param("m, neighbours within it steer a BOIDS follower", POSITIVE)
    separation_range: float = param(
        "m, neighbours closer than this push apart (< sensing_range)", POSITIVE
    )
    w_separation: float = param("|V_des| of a separating follower, in units of speed", NON_NEGATIVE)
    w_alignment: float = param("weight of alignment", NON_NEGATIVE)
    w_cohesion: float = param("weight of cohesion", NON_NEGATIVE)
    w_leader: float = param("weight of leader following", NON_NEGATIVE)
    speed: float = param("m/s, |V_des| of one unit-weight steering vector", POSITIVE)
    dt: float = field(kw_only=True)  # s, q_des = q_i + V_des dt: one control period

    def __post_init__(self) -> None:
        check_fields(self)
        if not self.separation_range < self.sensing_range:
            raise ValueError("parameter 'boids.separation_range' must be < boids.sensing_range")
        if not self.dt > 0:
            raise ValueError(f"the control period dt must be > 0 s, got {self.dt}")


class BoidsFollowers:
    """The BOIDS planners of a set of followers, planned together: one compiled pass over the
    swarm state (:func:`_boids_round`) gives each follower's neighbours, separation, alignment,
    cohesion and leader terms, then the moving ones steer together
    (:func:`~tgi_planner.plan.steer_rows`)."""

    def __init__(self, follower_ids: list[int], leader_id: int, params: BoidsParams):
        self.follower_ids = list(follower_ids)
        self.leader_id = leader_id
        self.params = params

    def plan(self, state: SwarmArrays) -> list[Plan]:
        """Each follower's plan on ``state`` (in ``follower_ids`` order)."""
        p = self.params
        rows = state.rows_of(self.follower_ids)
        flock, count, v_des, target, to_leader = _boids_round(
            rows,
            state.x,
            state.y,
            state.vx,
            state.vy,
            state.tracked,
            state.id == self.leader_id,
            # floats, whatever the YAML wrote: one compiled signature for every run
            tuple(map(float, (p.sensing_range, p.separation_range, p.w_separation, p.w_alignment))),
            tuple(map(float, (p.w_cohesion, p.w_leader, p.speed))),
        )
        ids = np.asarray(self.follower_ids)[flock].tolist()
        at = rows[flock]
        steered = iter(
            steer_rows(
                ids,
                PlanMode.FLOCK,
                ALGORITHM,
                np.column_stack((state.x[at], state.y[at])),
                v_des[flock],
                p.dt,
                count[flock].astype(float).tolist(),
                target_cyborg_id=np.where(to_leader[flock], self.leader_id, -1).tolist(),
                target_position=list(map(tuple, target[flock].tolist())),
            )
        )
        return [
            next(steered) if flock[k] else Plan(cyborg_id, PlanMode.HOLD, ALGORITHM)
            for k, cyborg_id in enumerate(self.follower_ids)
        ]


@numba.njit(cache=True)
def _unit(vx: float, vy: float) -> tuple[float, float]:
    """(vx, vy) / |(vx, vy)|, or the zero vector for one shorter than 1e-12."""
    n = math.hypot(vx, vy)
    return (vx / n, vy / n) if n > 1e-12 else (0.0, 0.0)


@numba.njit(cache=True)
def _mean(values: np.ndarray, count: int) -> float:
    """The mean of ``values[:count]``, summed as numpy sums a contiguous array: its identity 0.0
    plus the pairwise sum (below 8 terms in turn from -0.0, else 8 running sums joined as a
    tree, then the rest)."""
    if count < 8:
        total = -0.0
        for j in range(count):
            total += values[j]
        return (0.0 + total) / count
    r = values[:8].copy()
    j = 8
    while j < count - count % 8:
        for b in range(8):
            r[b] += values[j + b]
        j += 8
    total = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while j < count:
        total += values[j]
        j += 1
    return (0.0 + total) / count


@numba.njit(cache=True)
def _boids_round(rows, x, y, vx, vy, tracked, is_leader, ranges, weights):
    """Each follower's BOIDS terms at its ``rows`` of the state (-1: not in it), the arithmetic
    as the rule reads (this module's docstring) and in numpy's order, so that every value is
    the one the per-follower numpy code gave to the bit: whether it flocks (else it holds: not
    tracked, or no neighbour), its neighbour count, V_des (m/s), its target (m) and whether
    that is the leader."""
    sensing_range, separation_range, w_separation, w_alignment = ranges
    w_cohesion, w_leader, speed = weights
    k, n = len(rows), len(x)
    flock = np.zeros(k, dtype=np.bool_)
    count = np.zeros(k, dtype=np.int64)
    v_des = np.zeros((k, 2))
    target = np.zeros((k, 2))
    to_leader = np.zeros(k, dtype=np.bool_)
    dx, dy, d = np.empty(n), np.empty(n), np.empty(n)
    nvx, nvy = np.empty(n), np.empty(n)
    for f in range(k):
        i = rows[f]
        if i < 0 or not tracked[i]:
            continue
        m, leader = 0, -1
        for j in range(n):  # N_i in row order: tracked, 0 < d <= r_s
            ox, oy = x[j] - x[i], y[j] - y[i]
            dist = math.hypot(ox, oy)
            if j != i and tracked[j] and 0.0 < dist <= sensing_range:
                dx[m], dy[m], d[m], nvx[m], nvy[m] = ox, oy, dist, vx[j], vy[j]
                if leader < 0 and is_leader[j]:
                    leader = m
                m += 1
        if m == 0:
            continue
        flock[f], count[f] = True, m
        if w_separation > 0:
            sx, sy, close = 0.0, 0.0, 0
            for j in range(m):
                if d[j] <= separation_range:
                    dd = max(d[j], MIN_TERM_DISTANCE)
                    sx += dx[j] / (dd * dd)
                    sy += dy[j] / (dd * dd)
                    close += 1
            ax, ay = _unit(-sx, -sy)
            if close and (ax != 0.0 or ay != 0.0):
                scale = speed * w_separation
                v_des[f, 0], v_des[f, 1] = scale * ax, scale * ay
                target[f, 0] = x[i] + sensing_range * ax
                target[f, 1] = y[i] + sensing_range * ay
                continue
        alx, aly = _unit(_mean(nvx, m), _mean(nvy, m))
        cx, cy = 0.0, 0.0
        for j in range(m):
            cx += dx[j]
            cy += dy[j]
        cx, cy = cx / m, cy / m
        cox, coy = _unit(cx, cy)
        fx, fy = _unit(dx[leader], dy[leader]) if leader >= 0 else (0.0, 0.0)
        v_des[f, 0] = speed * (w_alignment * alx + w_cohesion * cox + w_leader * fx)
        v_des[f, 1] = speed * (w_alignment * aly + w_cohesion * coy + w_leader * fy)
        to_leader[f] = leader >= 0
        target[f, 0] = x[i] + (dx[leader] if leader >= 0 else cx)
        target[f, 1] = y[i] + (dy[leader] if leader >= 0 else cy)
    return flock, count, v_des, target, to_leader
