"""Properties of the planners over random swarms (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from cyborg_common.contract import STEERED_MODES
from cyborg_common.swarm_state import SwarmArrays
from tgi_planner.boids import BoidsFollowers, BoidsParams
from tgi_planner.neighbourhood import TWO_PI
from tgi_planner.tgi import TGIFollowers, TGIParams

P = TGIParams(
    sensing_range=1.0,
    free_range=0.25,
    free_threshold=3,
    sectors=18,
    leader_weight=19.0,
    k_m=1.0,
    k_r=0.01,
    cohesion="paper",
    dt=0.1,
)
B = BoidsParams(
    sensing_range=1.0,
    separation_range=0.15,
    w_separation=1.5,
    w_alignment=1.0,
    w_cohesion=1.0,
    w_leader=1.0,
    speed=0.05,
    dt=0.1,
)

coord = st.floats(0.0, 3.5, allow_nan=False)
swarms = st.integers(2, 25).flatmap(
    lambda n: st.tuples(
        st.lists(st.tuples(coord, coord), min_size=n, max_size=n),
        st.lists(st.floats(-math.pi, math.pi), min_size=n, max_size=n),
        st.lists(st.booleans(), min_size=n, max_size=n),
    )
)


def build(data) -> SwarmArrays:
    xy, headings, tracked = data
    s = SwarmArrays.empty(len(xy))
    s.x[:], s.y[:] = np.array(xy).T
    s.heading[:] = headings
    s.tracked[:] = np.array(tracked) | (np.arange(len(xy)) < 2)  # the leader and follower 1 tracked
    s.vx[:], s.vy[:] = 0.03 * np.cos(s.heading), 0.03 * np.sin(s.heading)
    s.role[0] = 0
    return s


@settings(max_examples=200, deadline=None)
@given(swarms)
def test_desired_orientation_is_unit_or_absent_and_targets_are_sensed(data):
    s = build(data)
    followers = range(1, len(s))
    tgi = TGIFollowers(list(followers), 0, P).plan(s)
    boids = BoidsFollowers(list(followers), 0, B).plan(s)
    for plans in (tgi, boids):
        for cid, plan in zip(followers, plans, strict=True):
            if plan.mode in STEERED_MODES:
                assert math.isclose(math.hypot(*plan.desired_orientation), 1.0, rel_tol=1e-9)
                assert np.all(np.isfinite(plan.desired_position))
            else:
                assert plan.desired_velocity is None and plan.desired_orientation is None
            if plan.target_cyborg_id >= 0:
                j = s.index_of(plan.target_cyborg_id)
                assert s.tracked[j] and plan.target_cyborg_id != cid
                assert (
                    0 < math.dist(s.positions[j], s.positions[s.index_of(cid)]) <= P.sensing_range
                )


def rotate(s: SwarmArrays, angle: float, shift: np.ndarray) -> SwarmArrays:
    r = s.copy()
    c, si = math.cos(angle), math.sin(angle)
    r.x[:] = c * s.x - si * s.y + shift[0]
    r.y[:] = si * s.x + c * s.y + shift[1]
    r.vx[:], r.vy[:] = c * s.vx - si * s.vy, si * s.vx + c * s.vy
    r.heading[:] = np.mod(s.heading + angle + math.pi, TWO_PI) - math.pi
    return r


def generic(s: SwarmArrays, i: int) -> bool:
    """No neighbour of i sits within rounding of a range or sector border, and no two cyborgs
    within rounding of each other (the target cyborg's tie-breaks round distances to 1 nm)."""
    pairs = np.hypot(*(s.positions[:, None, :] - s.positions[None, :, :]).transpose(2, 0, 1))
    if np.any(pairs[np.triu_indices(len(s), 1)] < 1e-6):
        return False
    off = s.positions - s.positions[i]
    d = np.hypot(*off.T)
    rel = np.mod(np.arctan2(off[:, 1], off[:, 0]) - s.heading[i], TWO_PI) * (P.sectors / TWO_PI)
    near_border = np.abs(rel - np.round(rel)) < 1e-6
    near_range = (np.abs(d - P.sensing_range) < 1e-6) | (np.abs(d - P.free_range) < 1e-6)
    mask = np.arange(len(s)) != i
    return not np.any((near_border | near_range | (d < 1e-6))[mask])


@settings(max_examples=200, deadline=None)
@given(swarms, st.floats(-math.pi, math.pi), st.floats(-5, 5), st.floats(-5, 5))
def test_rotating_and_translating_the_swarm_rotates_the_plan(data, angle, dx, dy):
    s = build(data)
    moved = rotate(s, angle, np.array([dx, dy]))
    c, si = math.cos(angle), math.sin(angle)
    followers = list(range(1, len(s)))
    for cid in followers:
        assume(generic(s, cid))
    before, after = (TGIFollowers(followers, 0, P).plan(state) for state in (s, moved))
    for a, b in zip(before, after, strict=True):
        assert (a.mode, a.target_sector, a.target_cyborg_id) == (
            b.mode,
            b.target_sector,
            b.target_cyborg_id,
        )
        assert math.isclose(a.weighted_neighbour_count, b.weighted_neighbour_count)
        if a.desired_velocity is not None:
            vx, vy = a.desired_velocity
            np.testing.assert_allclose(
                b.desired_velocity, (c * vx - si * vy, si * vx + c * vy), atol=1e-9
            )
