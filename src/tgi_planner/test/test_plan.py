"""tgi_planner.plan: a plan's message values and a planner's round of plans (pure)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cyborg_common.contract import PlanMode
from tgi_planner.plan import Plan, round_of, steer

MTC = Plan(
    4,
    PlanMode.MOVE_TOWARD_CROWD,
    "tgi",
    weighted_neighbour_count=3.5,
    target_sector=17,
    target_cyborg_id=0,
    target_position=(1.0, 2.0),
    desired_velocity=(0.0, 0.05),
    desired_position=(0.5, 0.3),
)
FREE = Plan(7, PlanMode.FREE_MOTION, "tgi", weighted_neighbour_count=7.0)


def test_a_round_carries_each_plan_in_its_row():
    r = round_of([MTC, FREE], 12.5, "world")
    assert (r.stamp, r.frame_id, r.algorithm, len(r)) == (12.5, "world", "tgi", 2)
    assert r.cyborg_id.tolist() == [4, 7] and r.mode.tolist() == [2, 1]
    assert r.weighted_neighbour_count.tolist() == [3.5, 7.0]
    assert r.target_sector.tolist() == [17, -1] and r.target_cyborg_id.tolist() == [0, -1]
    assert r.target_x.tolist() == [1.0, 0.0] and r.target_y.tolist() == [2.0, 0.0]
    assert r.desired_orientation.tolist() == [pytest.approx(math.pi / 2), 0.0]
    assert r.desired_x.tolist() == [0.5, 0.0] and r.desired_y.tolist() == [0.3, 0.0]
    assert r.desired_vx.tolist() == [0.0, 0.0] and r.desired_vy.tolist() == [0.05, 0.0]


def test_a_round_is_one_algorithms_plans():
    with pytest.raises(ValueError, match=r"one algorithm's plans, got \['boids', 'tgi'\]"):
        round_of([MTC, Plan(9, PlanMode.FLOCK, "boids")], 0.0, "world")
    with pytest.raises(ValueError, match="got none"):
        round_of([], 0.0, "world")


def test_a_vanishing_desired_velocity_holds():
    held = steer(3, PlanMode.MOVE_TOWARD_CROWD, "tgi", np.zeros(2), np.zeros(2), 0.1)
    assert held.mode is PlanMode.HOLD and held.desired_orientation is None
    assert held.message_orientation == 0.0 and held.message_target == (0.0, 0.0)
