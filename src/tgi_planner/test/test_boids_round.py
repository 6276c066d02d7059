"""The compiled BOIDS round (tgi_planner.boids.BoidsFollowers, all followers in one pass) plans
as the per-follower numpy rule it replaced (cyborg_test_common.boids_reference): every plan of a
simulated trial's states, and of random swarms with close pairs, the leader in and out of range
and resting insects, is the same plan."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from cyborg_common.contract import PlanMode
from cyborg_common.swarm_state import SwarmArrays
from cyborg_test_common.boids_reference import BoidsFollower
from cyborg_test_common.round_oracle import BothRules, trial_beside
from tgi_planner.boids import BoidsFollowers, BoidsParams


def per_follower(round_: BoidsFollowers) -> list[BoidsFollower]:
    """The per-follower rule for each of the round's followers."""
    return [BoidsFollower(i, round_.leader_id, round_.params) for i in round_.follower_ids]


def test_a_trials_states_get_the_per_follower_rules_plans():
    both = trial_beside("boids", 3, 20.0, per_follower)
    assert len(both.plans) == 19 * 200 and both.differences == []
    assert Counter(plan.mode for plan in both.plans)[PlanMode.FLOCK] > 0


PARAMS = BoidsParams(
    sensing_range=0.8,
    separation_range=0.2,
    w_separation=1.5,
    w_alignment=1.0,
    w_cohesion=0.7,
    w_leader=1.3,
    speed=0.05,
    dt=0.05,
)


@pytest.mark.parametrize("n, spread", [(20, 0.6), (20, 0.15), (60, 0.3)])
def test_random_swarms_get_the_per_follower_rules_plans(n, spread):
    rng = np.random.default_rng(n + int(100 * spread))
    round_ = BoidsFollowers(list(range(1, n)), 0, PARAMS)
    both = BothRules(round_, per_follower(round_))
    targets = Counter()
    for k in range(60):
        s = SwarmArrays.empty(n, stamp=0.05 * k)
        s.x[:], s.y[:] = rng.normal(1.0, spread, (2, n))
        s.x[1], s.y[1] = s.x[2], s.y[2]  # coincident: left out of each other's neighbourhoods
        s.tracked[:] = rng.random(n) > 0.1
        s.vx[:], s.vy[:] = rng.normal(0, 0.03, (2, n)) * (rng.random(n) > 0.3)  # some at rest
        s.role[:] = s.id != 0
        for plan in both.plan(s):
            targets[(plan.mode, plan.target_cyborg_id)] += 1
    assert both.differences == []
    # separating (no target cyborg), following the leader, and holding all met
    assert {(PlanMode.FLOCK, -1), (PlanMode.FLOCK, 0), (PlanMode.HOLD, -1)} <= set(targets)


def test_a_follower_absent_from_the_state_or_untracked_holds():
    s = SwarmArrays.empty(3)
    s.x[:] = [0.0, 0.1, 0.2]
    s.tracked[:] = [True, False, True]
    plans = BoidsFollowers([1, 2, 7], 0, PARAMS).plan(s)
    assert [p.mode for p in plans] == [PlanMode.HOLD, PlanMode.FLOCK, PlanMode.HOLD]
    assert math.isclose(math.hypot(*plans[1].desired_velocity), 1.5 * 0.05)  # separated from 0
