"""The TGI round (tgi_planner.tgi.TGIFollowers, all followers decided together) plans as the
per-follower rule it replaced (cyborg_test_common.tgi_reference), under the paper's rule and the
relay: every plan of a simulated trial's states, and of random swarms, is the same plan, to the
bit. (The gather rule was written on the round alone: test_tgi.py.)"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import replace

import numpy as np
import pytest

from cyborg_common.contract import PlanMode
from cyborg_common.swarm_state import SwarmArrays
from cyborg_test_common.round_oracle import BothRules, trial_beside
from cyborg_test_common.tgi_reference import SensingGraph, TGIFollower
from tgi_planner.tgi import TGIFollowers, TGIParams


def per_follower(round_: TGIFollowers) -> list[TGIFollower]:
    """The per-follower rule for each of the round's followers, sharing one sensing graph."""
    graph = SensingGraph(round_.params.sensing_range)
    return [
        TGIFollower(int(i), round_.leader_id, round_.params, graph) for i in round_.follower_ids
    ]


@pytest.mark.parametrize("algorithm", ["tgi", "tgi_relay"])
def test_a_trials_states_get_the_per_follower_rules_plans(algorithm):
    both = trial_beside(algorithm, 3, 20.0, per_follower)
    assert len(both.plans) == 19 * 200  # 19 followers, 20 s at the 10 Hz control rate
    assert both.differences == []
    modes = Counter(plan.mode for plan in both.plans)
    assert modes[PlanMode.FREE_MOTION] and modes[PlanMode.MOVE_TOWARD_CROWD]
    # the lost leader's last known position was a target (target cyborg -1 in the paper rule)
    assert any(p.target_cyborg_id == -1 and p.target_position for p in both.plans)


def random_swarm(rng: np.random.Generator, n: int, stamp: float, spread: float) -> SwarmArrays:
    """``n`` cyborgs around (1, 1) m (``spread`` m), the leader id 0, a tenth untracked, some
    on top of each other."""
    s = SwarmArrays.empty(n, stamp=stamp)
    s.x[:], s.y[:] = rng.normal(1.0, spread, (2, n))
    s.x[1] = s.x[2]
    s.y[1] = s.y[2]  # coincident: left out of each other's neighbourhoods
    s.heading[:] = rng.uniform(-math.pi, math.pi, n)
    s.tracked[:] = rng.random(n) > 0.1
    s.role[:] = s.id != 0
    return s


# ranges, threshold and weight unlike the paper profile's, so the rules meet other cases
PARAMS = TGIParams(
    sensing_range=0.8,
    free_range=0.25,
    free_threshold=4,
    sectors=8,
    leader_weight=2.5,
    k_m=0.5,
    k_r=0.01,
    cohesion="paper",
    dt=0.05,
)


@pytest.mark.parametrize("cohesion", ["paper", "relay"])
@pytest.mark.parametrize("n, spread", [(20, 0.6), (60, 0.3)])
def test_random_swarms_get_the_per_follower_rules_plans(cohesion, n, spread):
    rng = np.random.default_rng(n)
    params = replace(PARAMS, cohesion=cohesion)
    round_ = TGIFollowers(list(range(1, n)), 0, params)
    both = BothRules(round_, per_follower(round_))
    for k in range(60):
        both.plan(random_swarm(rng, n, 0.05 * k, spread))
    assert both.differences == []
    assert {p.mode for p in both.plans} == {
        PlanMode.HOLD,
        PlanMode.FREE_MOTION,
        PlanMode.MOVE_TOWARD_CROWD,
    }


def test_a_follower_absent_from_the_state_holds_and_an_empty_state_is_planned():
    state = random_swarm(np.random.default_rng(1), 7, 0.0, 0.3)  # ids 0 to 6
    state.tracked[:] = True
    plans = TGIFollowers([1, 7], 0, PARAMS).plan(state)
    assert [p.cyborg_id for p in plans] == [1, 7]
    assert plans[0] == TGIFollower(1, 0, PARAMS).plan(state) and plans[1].mode is PlanMode.HOLD
    plans = TGIFollowers([1, 7], 0, PARAMS).plan(SwarmArrays.empty(0))
    assert [(p.cyborg_id, p.mode) for p in plans] == [(1, PlanMode.HOLD), (7, PlanMode.HOLD)]


def test_a_retuned_round_plans_as_one_built_with_its_values_and_keeps_its_rule():
    rng = np.random.default_rng(3)
    states = [random_swarm(rng, 12, 0.1 * k, 1.0) for k in range(1, 6)]
    live = TGIFollowers(list(range(1, 12)), 0, PARAMS)
    for state in states[:2]:
        live.plan(state)
    retuned = replace(PARAMS, free_threshold=1, sectors=8, free_range=0.5)
    live.retune(retuned)
    fresh = TGIFollowers(list(range(1, 12)), 0, retuned)
    for state in states[:2]:  # the same memory of the leader
        fresh.plan(state)
    assert [live.plan(s) for s in states[2:]] == [fresh.plan(s) for s in states[2:]]
    with pytest.raises(ValueError, match=r"tgi.cohesion cannot change while running"):
        live.retune(replace(retuned, cohesion="relay"))
    with pytest.raises(ValueError, match="dt cannot change"):
        live.retune(replace(retuned, dt=0.5))
