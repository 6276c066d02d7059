"""The TGI rule on hand-made configurations (tgi_planner.tgi)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cyborg_common.contract import PlanMode
from cyborg_common.swarm import SwarmDefinition
from cyborg_test_common.planner_params import GOAL_PARAMS
from cyborg_test_common.swarm_factory import swarm
from tgi_planner.factory import FOLLOWER_DEFAULTS, build_followers, hears_leader
from tgi_planner.plan import Plan, round_of
from tgi_planner.tgi import LeaderAnnouncement, TGIFollowers, TGIParams

# 4 sectors of 90 degrees: sector 0 is [0, 90) degrees left of the heading, 1 [90, 180), ...
P = TGIParams(
    sensing_range=1.0,
    free_range=0.2,
    free_threshold=2,
    sectors=4,
    leader_weight=3.0,
    k_m=1.0,
    k_r=0.0,
    cohesion="paper",
    dt=0.1,
)
# the conventional controller that drives gather's called followers (the leader's), its stall
# window short so that a test sees an escape soon
GOAL = replace(GOAL_PARAMS, arrival_tolerance=0.0, stall_window=2.0, escape_duration=1.0)
ME = 5  # the follower under test, at the origin facing +x unless a test says otherwise


class TGIFollower:
    """One follower's TGI planner: a round of one (the leader is id 0)."""

    def __init__(self, me: int, params: TGIParams, announcement: LeaderAnnouncement | None = None):
        goal = GOAL if params.cohesion == "gather" else None
        self.round = TGIFollowers([me], 0, params, announcement, goal)

    def plan(self, state) -> Plan:
        return self.round.plan(state)[0]


def plan(cyborgs, params=P, me=ME, follower=None):
    f = follower or TGIFollower(me, params)
    return f.plan(swarm(cyborgs))


def at(cid, bearing_deg, dist, **kw):
    a = math.radians(bearing_deg)
    return (cid, dist * math.cos(a), dist * math.sin(a))


# --- FM / MTC ---------------------------------------------------------------------------------


def test_free_motion_when_m_exceeds_M():
    p = plan([(ME, 0, 0), at(1, 10, 0.1), at(2, 100, 0.1), at(3, 200, 0.15)])
    assert p.mode is PlanMode.FREE_MOTION
    assert p.weighted_neighbour_count == 3
    assert p.desired_velocity is None and p.desired_orientation is None


def test_m_equal_to_M_is_move_toward_crowd():
    p = plan([(ME, 0, 0), at(1, 10, 0.1), at(2, 100, 0.1), at(3, 45, 0.5)])
    assert p.weighted_neighbour_count == 2
    assert p.mode is PlanMode.MOVE_TOWARD_CROWD


def test_free_range_border_is_inside():
    p = plan([(ME, 0, 0), at(1, 10, 0.2), at(2, 100, 0.2), at(3, 200, 0.2)])
    assert p.mode is PlanMode.FREE_MOTION


def test_leader_in_free_range_weighs_leader_weight():
    p = plan([(ME, 0, 0), at(0, 30, 0.1)])
    assert p.weighted_neighbour_count == 3.0
    assert p.mode is PlanMode.FREE_MOTION


def test_untracked_neighbours_do_not_count():
    p = plan([(ME, 0, 0), at(1, 10, 0.1), at(2, 100, 0.1), (3, 0.0, -0.1, 0.0, False)])
    assert p.weighted_neighbour_count == 2 and p.mode is PlanMode.MOVE_TOWARD_CROWD


# --- sectors ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "bearing, sector",
    [
        (10, 0),
        (89.9, 0),
        (90, 1),
        (100, 1),
        (179.9, 1),
        (180, 2),
        (190, 2),
        (269.9, 2),
        (270, 3),
        (359.9, 3),
        (0, 0),
    ],
)
def test_sector_binning_and_borders(bearing, sector):
    p = plan([(ME, 0, 0), at(1, bearing, 0.5)])
    assert p.target_sector == sector and p.target_cyborg_id == 1


def test_sectors_across_plus_minus_pi():
    # Facing +x: just below +pi is sector 1, +pi itself and just past it (atan2 = -pi + tiny) sector
    # 2 ...
    assert (
        plan([(ME, 0, 0), (1, -0.5, 1e-9)]).target_sector == 1
    )  # atan2 = +pi - tiny: sector 1 (< 180)
    assert plan([(ME, 0, 0), (1, -0.5, 0.0)]).target_sector == 2  # exactly pi: border, sector 2
    assert (
        plan([(ME, 0, 0), (1, -0.5, -1e-9)]).target_sector == 2
    )  # atan2 = -pi + tiny: 180+ degrees
    # ... and laid out from the heading: facing -x (pi), a neighbour at -pi + tiny is just left.
    assert plan([(ME, 0, 0, math.pi), (1, -0.5, -1e-9)]).target_sector == 0
    assert plan([(ME, 0, 0, -math.pi), (1, -0.5, 1e-9)]).target_sector == 3


def test_sectors_follow_the_heading():
    p = plan([(ME, 0, 0, math.pi / 2), at(1, 100, 0.5)])  # 10 degrees left of a heading of +y
    assert p.target_sector == 0


# --- target sector and target cyborg ----------------------------------------------------------


def test_leader_in_range_makes_its_sector_the_target():
    p = plan([(ME, 0, 0), at(1, 10, 0.5), at(2, 20, 0.6), at(0, 200, 0.8)])
    assert p.target_sector == 2 and p.target_cyborg_id == 0
    np.testing.assert_allclose(p.target_position, swarm([at(0, 200, 0.8)]).positions[0])


def test_leader_out_of_range_does_not_count():
    p = plan([(ME, 0, 0), at(1, 10, 0.5), at(2, 20, 0.6), at(0, 200, 1.2)])
    assert p.target_sector == 0 and p.target_cyborg_id in (1, 2)


def test_crowd_outweighs_leader_when_larger():
    p = plan(
        [
            (ME, 0, 0),
            at(1, 10, 0.5),
            at(2, 20, 0.6),
            at(3, 30, 0.7),
            at(4, 40, 0.8),
            at(0, 200, 0.8),
        ]
    )
    assert p.target_sector == 0


def test_ties_go_to_the_least_turn_then_left():
    assert (
        plan([(ME, 0, 0), at(1, 100, 0.5), at(2, 260, 0.5)]).target_sector == 1
    )  # equal turns: left
    assert plan([(ME, 0, 0), at(1, 10, 0.5), at(2, 200, 0.5)]).target_sector == 0  # less turn
    assert (
        plan([(ME, 0, 0), at(1, 300, 0.5), at(2, 150, 0.5)]).target_sector == 3
    )  # 45 < 135 degrees


def test_target_cyborg_is_the_member_nearest_the_centroid():
    p = plan([(ME, 0, 0), at(1, 10, 0.3), at(2, 45, 0.5), at(3, 80, 0.9)])
    assert p.target_cyborg_id == 2


def test_two_members_tie_to_the_nearer_one():
    p = plan([(ME, 0, 0), at(1, 20, 0.8), at(2, 60, 0.4)])
    assert p.target_cyborg_id == 2


# --- desired motion ---------------------------------------------------------------------------


def test_desired_motion_follows_the_formulas():
    params = TGIParams(**{**P.__dict__, "k_m": 0.5, "k_r": 0.02})
    cyborgs = [(ME, 1.0, 1.0), (1, 1.4, 1.3), (2, 0.5, 1.0)]
    p = plan(cyborgs, params)
    q_i = np.array([1.0, 1.0])
    q1, q2 = np.array([1.4, 1.3]), np.array([0.5, 1.0])
    assert p.target_cyborg_id == 1  # sector 0 (left-front) beats sector 2 (behind): less turn
    f_m = q1 - q_i
    f_r = -((q1 - q_i) / 0.25 + (q2 - q_i) / 0.25)
    v = 0.5 * f_m + 0.02 * f_r
    np.testing.assert_allclose(p.desired_velocity, v)
    np.testing.assert_allclose(p.desired_position, q_i + v * 0.1)
    # o_des = phi(f_m) (eq. 5): toward the target cyborg, without the repulsion term
    np.testing.assert_allclose(p.desired_orientation, f_m / np.linalg.norm(f_m))


def test_repulsion_alone_points_away_from_neighbours():
    params = TGIParams(**{**P.__dict__, "k_m": 0.0, "k_r": 1.0})
    p = plan([(ME, 0, 0), (1, 0.5, 0.0)], params)
    np.testing.assert_allclose(p.desired_velocity, (-2.0, 0.0))
    np.testing.assert_allclose(p.desired_orientation, (-1.0, 0.0), atol=1e-12)  # V_des's


def test_cancelling_attraction_and_repulsion_holds():
    # One neighbour at 0.5 m: k_m f_m = 0.5 * 0.5 = 0.25 toward, k_r f_r = 0.125 * 2 = 0.25 away.
    params = TGIParams(**{**P.__dict__, "k_m": 0.5, "k_r": 0.125})
    assert plan([(ME, 0, 0), (1, 0.5, 0.0)], params).mode is PlanMode.HOLD


# --- lost leader, empty and degenerate neighbourhoods ----------------------------------------


def test_follower_heads_for_the_lost_leaders_last_known_position():
    f = TGIFollower(ME, P)
    seen = [(ME, 0, 0), (0, 0.6, 0.4), at(1, 200, 0.5)]
    assert f.plan(swarm(seen)).target_cyborg_id == 0
    lost = [(ME, 0.1, 0), (0, 0.6, 0.4, 0.0, False), at(1, 200, 0.5)]
    p = f.plan(swarm(lost))
    assert p.mode is PlanMode.MOVE_TOWARD_CROWD and p.target_cyborg_id == -1
    np.testing.assert_allclose(p.target_position, (0.6, 0.4))
    # close to it: hold and wait for the marker to come back
    assert f.plan(swarm([(ME, 0.55, 0.35), (0, 0.6, 0.4, 0.0, False)])).mode is PlanMode.HOLD
    # re-acquired: real-time tracking resumes
    assert f.plan(swarm([(ME, 0.55, 0.35), (0, 1.0, 0.4)])).target_cyborg_id == 0


def test_follower_that_did_not_see_the_leader_follows_the_crowd():
    f = TGIFollower(ME, P)
    f.plan(swarm([(ME, 0, 0), (0, 3.0, 0.0), at(1, 200, 0.5)]))  # leader beyond r_s
    p = f.plan(swarm([(ME, 0, 0), (0, 3.0, 0.0, 0.0, False), at(1, 200, 0.5)]))
    assert p.target_cyborg_id == 1


def test_free_motion_still_wins_while_the_leader_is_lost():
    f = TGIFollower(ME, P)
    f.plan(swarm([(ME, 0, 0), (0, 0.6, 0.4)]))
    p = f.plan(
        swarm(
            [
                (ME, 0, 0),
                (0, 0.6, 0.4, 0.0, False),
                at(1, 10, 0.1),
                at(2, 100, 0.1),
                at(3, 200, 0.1),
            ]
        )
    )
    assert p.mode is PlanMode.FREE_MOTION


# --- cohesion: relay (our extension) -------------------------------------------------------------

RELAY = TGIParams(**{**P.__dict__, "cohesion": "relay"})


def cluster(x: float, ids=range(1, 8)) -> list[tuple]:
    """Seven followers within 6 cm of (x, 0): each has six in its free range (m_i = 6 > 2)."""
    return [(i, x + 0.02 * (k % 3), 0.02 * (k // 3)) for k, i in enumerate(ids)]


def test_a_cluster_left_behind_stays_free_under_paper_tgi_and_rejoins_under_relay():
    big = TGIParams(**{**P.__dict__, "free_threshold": 5})  # M = 5, the paper profile's
    for params, expected in (
        (big, PlanMode.FREE_MOTION),
        (TGIParams(**{**big.__dict__, "cohesion": "relay"}), PlanMode.MOVE_TOWARD_CROWD),
    ):
        f = TGIFollower(1, params)
        f.plan(swarm([(0, 1.5, 0.0), *cluster(2.0)]))  # the leader 0.5 m ahead: connected
        p = f.plan(swarm([(0, 0.0, 0.0), *cluster(2.0)]))  # 2 m away: the group is cut off
        assert p.mode is expected
    assert p.algorithm == "tgi_relay" and p.target_cyborg_id == -1
    np.testing.assert_allclose(p.target_position, (1.5, 0.0))  # where it was last connected


def test_a_follower_connected_through_a_chain_of_neighbours_stays_free():
    chain = [(0, 0.0, 0.0), (8, 0.9, 0.0), (9, 1.8, 0.0)]  # each within r_s of the next
    f = TGIFollower(1, RELAY)
    assert f.plan(swarm([*chain, *cluster(2.7)])).mode is PlanMode.FREE_MOTION


def test_a_rejoining_follower_returns_to_the_paper_rule_near_the_point():
    f = TGIFollower(1, RELAY)
    f.plan(swarm([(0, 2.0, 0.0), *cluster(2.0)]))
    near = f.plan(swarm([(0, -1.0, 0.0), *cluster(2.1)]))  # within r_free of (2, 0)
    assert near.mode is PlanMode.FREE_MOTION


def test_followers_planned_in_one_round_plan_as_each_alone():
    first = swarm([(0, 1.5, 0.0), *cluster(2.0)])
    later = swarm([(0, 0.0, 0.0), *cluster(2.0)])  # the cluster cut off
    together = TGIFollowers(list(range(1, 8)), 0, RELAY)
    alone = [TGIFollower(i, RELAY) for i in range(1, 8)]
    for state in (first, later):
        assert together.plan(state) == [f.plan(state) for f in alone]
    assert {p.mode for p in together.plan(later)} == {PlanMode.MOVE_TOWARD_CROWD}


def test_with_the_leaders_marker_lost_relay_uses_its_last_known_position():
    f = TGIFollower(ME, RELAY)
    f.plan(swarm([(ME, 0, 0), (0, 0.6, 0.4), at(1, 200, 0.5)]))
    p = f.plan(swarm([(ME, 0.1, 0), (0, 0.6, 0.4, 0.0, False), at(1, 200, 0.5)]))
    assert p.mode is PlanMode.MOVE_TOWARD_CROWD and p.target_cyborg_id == -1
    np.testing.assert_allclose(p.target_position, (0.6, 0.4))


# --- cohesion: gather (our extension: the relay and the guide's call at the destination) ---------

GATHER = TGIParams(**{**P.__dict__, "cohesion": "gather"})


def announced(target: tuple[float, float]) -> LeaderAnnouncement:
    """The leader (id 0) has said it steers toward ``target``."""
    announcement = LeaderAnnouncement(0)
    announcement.hear(0, PlanMode.GO_TO_GOAL, target)
    return announcement


def test_once_the_leader_is_at_its_point_a_connected_crowd_is_called_there():
    state = swarm([(0, 2.0, 0.05), *cluster(1.4)])  # 0.6 m off: connected, and m_i > M
    assert TGIFollower(1, RELAY).plan(state).mode is PlanMode.FREE_MOTION
    p = TGIFollower(1, GATHER, announcement=announced((2.1, 0.0))).plan(state)
    assert p.mode is PlanMode.GO_TO_GOAL and p.algorithm == "tgi_gather"
    assert p.weighted_neighbour_count == 6
    np.testing.assert_allclose(p.target_position, (2.1, 0.0))  # the point, not the leader
    assert p.desired_heading == pytest.approx(0.0, abs=1e-9)  # straight at it


def test_before_the_leader_is_at_its_point_gather_is_the_relay():
    state = swarm([(0, 1.7, 0.0), *cluster(1.4)])  # 0.4 m short of it (goal region 0.3 m)
    f = TGIFollower(1, GATHER, announcement=announced((2.1, 0.0)))
    assert f.plan(state).mode is PlanMode.FREE_MOTION
    unheard = TGIFollower(1, GATHER)  # nothing announced yet
    assert unheard.plan(swarm([(0, 2.0, 0.0), *cluster(1.4)])).mode is PlanMode.FREE_MOTION
    away = TGIFollower(1, GATHER, announcement=announced((2.1, 0.0)))
    away.plan(swarm([(0, 1.4, 0.5), *cluster(1.4)]))  # connected, the leader short of it
    cut_off = away.plan(swarm([(0, 2.0, 0.0), *cluster(-0.4)]))  # the leader there, 2.4 m off
    assert cut_off.mode is PlanMode.MOVE_TOWARD_CROWD and cut_off.target_cyborg_id == -1
    np.testing.assert_allclose(cut_off.target_position, (1.4, 0.5))  # the relay's point


def test_at_the_meeting_place_a_follower_moves_freely():
    f = TGIFollower(ME, GATHER, announcement=announced((2.0, 0.0)))
    with_leader = [(ME, 1.8, 0.35), (0, 1.9, 0.2)]  # outside the region, the leader 0.18 m off
    assert plan(with_leader, follower=f).mode is PlanMode.FREE_MOTION
    alone_in_it = [(ME, 2.0, 0.25), (0, 1.8, -0.1)]  # in the region, no one in its free range
    assert plan(alone_in_it, follower=f).mode is PlanMode.FREE_MOTION
    assert plan(alone_in_it).mode is PlanMode.MOVE_TOWARD_CROWD  # where paper TGI steers it
    in_the_area = [(ME, 2.0, 0.55), (0, 1.8, -0.1)]  # 0.55 m off: in the goal area (0.6 m)
    assert plan(in_the_area, follower=f).mode is PlanMode.FREE_MOTION
    outside = [(ME, 2.0, 0.65), (0, 1.8, -0.1)]
    assert plan(outside, follower=f).mode is PlanMode.GO_TO_GOAL


def stuck_at(f: TGIFollower, seconds: float, x: float = 1.0) -> Plan:
    """A called follower that stays at (x, 0) for ``seconds`` at 10 Hz: its last plan."""
    for k in range(round(seconds * 10) + 1):
        p = f.plan(swarm([(0, 2.0, 0.0), (1, x, 0.0)], stamp=k * 0.1))
    return p


def test_a_called_follower_that_makes_no_progress_is_turned_aside_as_the_leader_is():
    f = TGIFollower(1, GATHER, announcement=announced((2.0, 0.0)))
    assert stuck_at(f, 1.9).desired_heading == pytest.approx(0.0, abs=1e-9)
    turned = stuck_at(f, 2.1)  # the stall window is 2 s: an escape 90 degrees off
    assert turned.mode is PlanMode.GO_TO_GOAL
    assert abs(turned.desired_heading) == pytest.approx(math.pi / 2)


def test_each_call_starts_the_approach_afresh():
    f = TGIFollower(1, GATHER, announcement=announced((2.0, 0.0)))
    stuck_at(f, 1.9)
    f.plan(swarm([(0, 2.0, 0.0), (1, 1.85, 0.0)], stamp=2.0))  # with the leader: free
    again = [f.plan(swarm([(0, 2.0, 0.0), (1, 1.0, 0.0)], stamp=2.1 + 0.1 * k)) for k in range(5)]
    assert all(p.desired_heading == pytest.approx(0.0, abs=1e-9) for p in again)  # no stall yet


def test_a_call_ends_when_the_leaders_marker_is_lost_and_starts_afresh_after():
    f = TGIFollower(1, GATHER, announcement=announced((2.0, 0.0)))
    stuck_at(f, 1.9)  # called, its progress window nearly full
    lost = f.plan(swarm([(0, 2.0, 0.0, 0.0, False), (1, 1.0, 0.0)], stamp=2.0))
    assert lost.mode is PlanMode.MOVE_TOWARD_CROWD and lost.target_cyborg_id == -1  # the paper's
    back = [f.plan(swarm([(0, 2.0, 0.0), (1, 1.0, 0.0)], stamp=2.1 + 0.1 * k)) for k in range(5)]
    assert all(p.desired_heading == pytest.approx(0.0, abs=1e-9) for p in back)  # no stall yet


def test_gather_followers_are_built_with_the_leaders_controller():
    values = {**FOLLOWER_DEFAULTS.load(), "algorithm": "tgi", "tgi.cohesion": "gather"}
    round_ = build_followers("tgi", [1], SwarmDefinition(size=20), values)
    assert round_.goal is not None and round_.goal.goal_radius == values["goal.radius"]
    with pytest.raises(ValueError, match="needs GoalParams"):
        TGIFollowers([1], 0, GATHER)


def test_only_the_leaders_steering_plans_announce_a_point():
    announcement = LeaderAnnouncement(0)
    announcement.hear(3, PlanMode.GO_TO_GOAL, (1.0, 1.0))  # a follower's (individual control)
    announcement.hear(0, PlanMode.HOLD, (0.0, 0.0))  # a HOLD without a target
    announcement.hear(0, PlanMode.GO_TO_GOAL, (math.nan, 1.0))
    assert announcement.target is None
    announcement.hear(0, PlanMode.GO_TO_GOAL, (2.0, 1.0))
    assert announcement.target == (2.0, 1.0)


def test_a_round_announces_what_its_leaders_plan_says():
    announcement = LeaderAnnouncement(0)
    follower = Plan(3, PlanMode.GO_TO_GOAL, "leader", target_position=(1.0, 1.0))
    announcement.hear_round(round_of([follower], 1.0, "world"))
    assert announcement.target is None
    leader = Plan(0, PlanMode.GO_TO_GOAL, "leader", target_position=(2.5, 0.5))
    announcement.hear_round(round_of([follower, leader], 1.0, "world"))
    assert announcement.target == (2.5, 0.5)


def test_nothing_in_range_holds():
    assert plan([(ME, 0, 0), (1, 2.0, 2.0)]).mode is PlanMode.HOLD
    assert plan([(ME, 0, 0)]).mode is PlanMode.HOLD


def test_coincident_neighbours_are_ignored_without_nan():
    params = TGIParams(**{**P.__dict__, "k_r": 0.05})
    p = plan([(ME, 0.3, 0.3), (1, 0.3, 0.3), (2, 0.8, 0.3)], params)
    assert p.target_cyborg_id == 2 and np.all(np.isfinite(p.desired_velocity))
    assert plan([(ME, 0.3, 0.3), (1, 0.3, 0.3)], params).mode is PlanMode.HOLD


def test_untracked_or_absent_follower_holds():
    assert plan([(ME, 0, 0, 0.0, False), at(1, 10, 0.5)]).mode is PlanMode.HOLD
    assert plan([at(1, 10, 0.5)]).mode is PlanMode.HOLD


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(free_range=1.0), "free_range"),
        (dict(free_range=0.0), "free_range"),
        (dict(sectors=1), "sectors"),
        (dict(free_threshold=-1), "free_threshold"),
        (dict(free_threshold=2.5), "free_threshold"),
        (dict(k_m=math.inf), "'tgi.k_m' = inf is invalid: must be finite"),
        (dict(k_r=math.nan), "'tgi.k_r' = nan is invalid: must be finite"),
        (dict(leader_weight=0.5), "leader_weight"),
    ],
)
def test_invalid_parameters_are_refused(change, message):
    with pytest.raises(ValueError, match=message):
        TGIParams(**{**P.__dict__, **change})


def test_the_gather_rule_hears_the_leader_however_it_was_chosen():
    assert hears_leader({"algorithm": "tgi_gather", "tgi.cohesion": "paper"})
    assert hears_leader({"algorithm": "tgi", "tgi.cohesion": "gather"})  # configured, not named
    assert not hears_leader({"algorithm": "tgi_relay", "tgi.cohesion": "gather"})
    assert not hears_leader({"algorithm": "boids"})
