"""The conventional controller (the leader's and individual control's), BOIDS, on hand-made
configurations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cyborg_common.config import LEADER_DEFAULTS
from cyborg_common.contract import PlanMode
from cyborg_common.swarm import SwarmDefinition
from cyborg_test_common.planner_params import GOAL_PARAMS as G
from cyborg_test_common.swarm_factory import swarm
from tgi_planner.boids import BoidsFollowers, BoidsParams
from tgi_planner.conventional import GoalParams, GoalPlanner, GoalPlanners
from tgi_planner.factory import FOLLOWER_DEFAULTS, build_followers, build_leader

GOAL = (3.0, 1.0)


def direction(plan) -> float:
    return math.degrees(plan.desired_heading)


# --- leader ------------------------------------------------------------------------------------


def test_leader_steers_to_the_goal_point_then_holds_while_inside_the_goal_region():
    g = GoalPlanner(0, G, GOAL)
    p = g.plan(swarm([(0, 1.0, 1.0)]))
    assert p.mode is PlanMode.GO_TO_GOAL and direction(p) == pytest.approx(0.0)
    np.testing.assert_allclose(p.target_position, GOAL)
    # inside the 0.3 m region but 0.2 m from the point: still steered, to the point
    p = g.plan(swarm([(0, 2.8, 1.0)], stamp=1.0))
    assert p.mode is PlanMode.GO_TO_GOAL and direction(p) == pytest.approx(0.0)
    # within 0.1 m: arrived, and it holds wherever it wanders inside the region ...
    modes = [
        g.plan(swarm([(0, x, 1.0)], stamp=2.0 + k)).mode
        for k, x in enumerate((2.91, 2.8, 2.71, 3.29))
    ]
    assert modes == [PlanMode.HOLD] * 4
    # ... until it leaves it; then it is steered back to the point
    p = g.plan(swarm([(0, 3.31, 1.0)], stamp=7.0))
    assert p.mode is PlanMode.GO_TO_GOAL and direction(p) == pytest.approx(180.0)
    assert g.plan(swarm([(0, 3.2, 1.0)], stamp=8.0)).mode is PlanMode.GO_TO_GOAL


PAPER = GoalParams(**{**G.__dict__, "arrival_tolerance": 0.0})


@pytest.mark.parametrize("x", [3.29, 3.05, 3.001, 2.7, 2.0])
def test_in_the_paper_profile_the_cyborg_is_steered_to_the_goal_point_throughout(x):
    g = GoalPlanner(0, PAPER, GOAL)
    g.plan(swarm([(0, 3.0, 1.0 + 1e-3)]))  # on the goal point: no hold to keep afterwards
    p = g.plan(swarm([(0, x, 1.0)], stamp=1.0))
    assert p.mode is PlanMode.GO_TO_GOAL
    assert direction(p) == pytest.approx(180.0 if x > 3.0 else 0.0)
    np.testing.assert_allclose(p.target_position, GOAL)


def test_no_stall_escape_leads_a_cyborg_away_from_inside_the_goal_region():
    # stuck 0.2 m from the goal point, inside the 0.3 m region, for five stall windows
    assert escapes(GoalPlanner(0, PAPER, GOAL), lambda t: (2.8, 1.0), 50.0) == []
    # the same stall 0.1 m outside the region escapes
    assert len(escapes(GoalPlanner(0, PAPER, GOAL), lambda t: (2.6, 1.0), 50.0)) >= 2


def test_an_escape_ends_on_entering_the_goal_region():
    g = GoalPlanner(0, PAPER, GOAL)
    seen = escapes(g, lambda t: (2.6, 1.0) if t < 12 else (2.75, 1.0), 20.0)
    assert seen == [(10.0, 11.5, pytest.approx(90.0))]  # stopped at 12 s, not after 5 s


def test_a_new_goal_means_arriving_again():
    g = GoalPlanner(0, G, GOAL)
    assert g.plan(swarm([(0, 3.0, 1.0)])).mode is PlanMode.HOLD
    g.set_goal((3.0, 1.2))
    assert (
        g.plan(swarm([(0, 3.0, 1.0)], stamp=1.0)).mode is PlanMode.GO_TO_GOAL
    )  # 0.2 m from the new point


@pytest.mark.parametrize("tolerance", [-0.1, 0.31, math.nan])
def test_the_arrival_tolerance_must_lie_within_the_goal_region(tolerance):
    with pytest.raises(ValueError, match="arrival_tolerance"):
        GoalParams(
            goal_radius=0.3,
            arrival_tolerance=tolerance,
            speed_gain=1.0,
            stall_window=10.0,
            stall_progress=0.05,
            escape_angle=math.pi / 2,
            escape_duration=5.0,
            stall_radius=0.3,
            max_escalations=3,
            dt=0.1,
        )
    with pytest.raises(ValueError, match="arrival_tolerance"):
        GoalParams(**{**G.__dict__, "arrival_tolerance": tolerance})


def escapes(g: GoalPlanner, track, until: float) -> list[tuple[float, float, float]]:
    """(start s, end s, degrees off the goal direction) of each escape of ``g`` along
    ``track(t) -> (x, y)``."""
    out, current = [], None
    for t in np.arange(0, until, 0.5):
        x, y = track(t)
        to_goal = math.degrees(math.atan2(GOAL[1] - y, GOAL[0] - x))
        heading = (direction(g.plan(swarm([(0, x, y)], stamp=t))) - to_goal + 180) % 360 - 180
        if abs(heading) > 1e-6 and current is None:
            current = [t, t, heading]
        elif abs(heading) > 1e-6:
            current[1] = t
        elif current is not None:
            out.append(tuple(current))
            current = None
    return out


def test_stalls_at_one_obstacle_double_the_escape_on_one_side_then_try_the_other():
    # stuck at one point (a wide rock): stalls at 10 s, then a full window after each escape
    seen = escapes(GoalPlanner(0, G, GOAL), lambda t: (1.0, 1.0), 100.0)
    starts = [s for s, _, _ in seen]
    lengths = [e - s + 0.5 for s, e, _ in seen]
    sides = [d for _, _, d in seen]
    assert starts[:4] == [10.0, 25.0, 45.0, 75.0]
    assert lengths[:4] == [5.0, 10.0, 20.0, 5.0]  # doubling, then the first duration again ...
    assert sides[:4] == pytest.approx([90.0, 90.0, 90.0, -90.0])  # ... on the other side


def test_a_stall_at_another_obstacle_starts_from_the_first_escape():
    # stuck, then moved 1 m on during the first escape: the next stall is somewhere else
    seen = escapes(GoalPlanner(0, G, GOAL), lambda t: (1.0, 1.0) if t < 12 else (1.0, 2.0), 40)
    assert [(s, e - s + 0.5) for s, e, _ in seen[:2]] == [(10.0, 5.0), (25.0, 5.0)]


def test_a_progressing_leader_never_escapes():
    g = GoalPlanner(0, G, GOAL)
    for t in np.arange(0, 30, 0.5):
        p = g.plan(swarm([(0, 0.1 + 0.02 * t, 1.0)], stamp=t))
        assert direction(p) == pytest.approx(0.0, abs=1e-6)


def test_leader_restarts_its_stall_clock_when_time_goes_back():
    g = GoalPlanner(0, G, GOAL)
    for t in np.arange(0, 9.5, 0.5):
        g.plan(swarm([(0, 1.0, 1.0)], stamp=100 + t))
    p = g.plan(swarm([(0, 1.0, 1.0)], stamp=0.0))  # a replay restarted
    assert direction(p) == pytest.approx(0.0)
    assert direction(g.plan(swarm([(0, 1.0, 1.0)], stamp=5.0))) == pytest.approx(0.0)
    for t in np.arange(100, 103, 0.5):  # stalled at once (no progress since t = 5) and escaping ...
        p = g.plan(swarm([(0, 1.0, 1.0)], stamp=t))
    assert direction(p) != pytest.approx(0.0)
    assert direction(g.plan(swarm([(0, 1.0, 1.0)], stamp=1.0))) == pytest.approx(
        0.0
    )  # ... until a restart


def test_untracked_leader_holds_and_new_goal_is_used():
    g = GoalPlanner(0, G, GOAL)
    assert g.plan(swarm([(0, 1.0, 1.0, 0.0, False)])).mode is PlanMode.HOLD
    g.set_goal((1.0, 3.0))
    assert direction(g.plan(swarm([(0, 1.0, 1.0)]))) == pytest.approx(90.0)


def test_goal_parameters_are_validated():
    with pytest.raises(ValueError, match="escape_angle"):
        GoalParams(**{**G.__dict__, "escape_angle": 4.0})
    with pytest.raises(ValueError, match="stall_window"):
        GoalParams(**{**G.__dict__, "stall_window": 0.0})


# --- BOIDS -------------------------------------------------------------------------------------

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


def boids(params: BoidsParams, state):
    """Follower 3's BOIDS plan on ``state``, the leader 0."""
    return BoidsFollowers([3], 0, params).plan(state)[0]


def test_boids_separation_acts_on_a_close_pair():
    p = boids(B, swarm([(3, 1.0, 1.0), (4, 1.08, 1.0)]))
    assert p.mode is PlanMode.FLOCK
    np.testing.assert_allclose(p.desired_velocity, (-0.075, 0.0))  # away, 1.5 x 0.05 m/s
    np.testing.assert_allclose(p.target_position, (0.0, 1.0))  # at the edge of its sensing range


def test_boids_separation_dominates_the_crowd_and_the_leader():
    """A touching pair with the leader and a crowd beyond the partner: separated, not steered
    on into the crowd (a weighted sum would point at the crowd here)."""
    crowd = [(k, 1.6 + 0.05 * k, 1.0) for k in range(5, 12)]
    p = boids(B, swarm([(3, 1.0, 1.0), (4, 1.05, 1.0), (0, 1.5, 1.0), *crowd]))
    assert p.desired_velocity[0] < 0 and p.target_cyborg_id == -1


def test_boids_with_zero_separation_weight_only_flocks():
    params = BoidsParams(**{**B.__dict__, "w_separation": 0.0})
    p = boids(params, swarm([(3, 1.0, 1.0), (4, 1.08, 1.0)]))
    assert p.desired_velocity[0] > 0  # cohesion toward the partner


def test_boids_without_close_neighbours_gathers():
    p = boids(B, swarm([(3, 1.0, 1.0), (4, 1.5, 1.0)]))
    assert p.desired_velocity[0] > 0


def test_boids_aligns_and_follows_the_leader():
    p = boids(
        BoidsParams(**{**B.__dict__, "w_cohesion": 0.0, "w_leader": 0.0}),
        swarm([(3, 1.0, 1.0), (4, 1.5, 1.0, 0.0, True, 0.0, 0.03)]),
    )
    assert direction(p) == pytest.approx(90.0)
    p = boids(B, swarm([(3, 1.0, 1.0), (0, 1.0, 1.6)]))
    assert direction(p) == pytest.approx(90.0) and p.target_cyborg_id == 0


def test_boids_alone_holds():
    assert boids(B, swarm([(3, 1.0, 1.0), (4, 3.0, 3.0)])).mode is PlanMode.HOLD


# --- individual control ------------------------------------------------------------------------


def test_individual_control_always_steers_at_the_goal():
    f = GoalPlanner(7, G, GOAL, "individual")
    p = f.plan(swarm([(7, 3.0, 0.0), (8, 3.05, 0.0)]))  # a neighbour at 5 cm changes nothing
    assert p.mode is PlanMode.GO_TO_GOAL and direction(p) == pytest.approx(90.0)
    assert (
        f.plan(swarm([(7, 3.0, 0.8)])).mode is PlanMode.GO_TO_GOAL
    )  # in the region, not yet arrived
    assert f.plan(swarm([(7, 3.0, 0.95)])).mode is PlanMode.HOLD
    assert f.plan(swarm([(7, 3.0, 0.8)])).mode is PlanMode.HOLD  # arrived: stays


def test_individual_control_is_the_leaders_conventional_controller_with_its_parameters():
    v = {**FOLLOWER_DEFAULTS.load(), "algorithm": "individual"}
    followers = build_followers("individual", [5], SwarmDefinition(size=20), v)
    leader = build_leader(0, LEADER_DEFAULTS.load())
    assert isinstance(followers, GoalPlanners)
    (follower,) = followers.planners
    assert isinstance(follower, GoalPlanner) and follower.params == leader.params
    assert followers.plan(swarm([(5, 1.0, 1.0)]))[0].algorithm == "individual"


def test_the_defaults_are_the_paper_profile_never_holding_at_the_goal():
    leader = build_leader(0, LEADER_DEFAULTS.load())
    assert leader.params.arrival_tolerance == 0.0
    goal = leader.goal
    for k in range(50):  # resting on the goal point: still steered at it
        p = leader.plan(swarm([(0, goal[0] + 0.01, goal[1], math.pi / 2)], stamp=0.1 * k))
        assert p.mode is PlanMode.GO_TO_GOAL


def test_individual_control_escapes_a_stall_as_the_leader_does():
    f = GoalPlanner(7, G, GOAL, "individual")
    plans = [f.plan(swarm([(7, 1.0, 1.0)], stamp=0.5 * k)) for k in range(25)]
    # stuck at (1, 1) for 10 s: the 11th second steers 90 degrees off the goal direction
    assert direction(plans[0]) == pytest.approx(0.0)
    assert abs(direction(plans[-1])) == pytest.approx(90.0)


def test_a_round_of_conventional_controllers_holds_those_it_cannot_see():
    planners = GoalPlanners([GoalPlanner(k, G, GOAL, "individual") for k in (3, 4, 5)])
    s = swarm([(3, 1.0, 1.0), (4, 1.0, 2.0, 0.0, False)])  # 4 untracked, 5 absent
    assert [p.mode for p in planners.plan(s)] == [PlanMode.GO_TO_GOAL, PlanMode.HOLD, PlanMode.HOLD]
    empty = swarm([])
    assert [p.mode for p in planners.plan(empty)] == [PlanMode.HOLD] * 3
