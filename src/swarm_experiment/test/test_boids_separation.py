"""The BOIDS baseline and the tracker with their shipped defaults: a slow follower touching a
neighbour is stimulated to move away (the paper's BOIDS: "intensive stimulation" of close
cyborgs, Fig. 4d), not left unstimulated by a pulse too weak to send."""

from __future__ import annotations

import math

from cyborg_common.contract import StimulusKind
from cyborg_common.parameter import from_values
from cyborg_test_common.swarm_factory import swarm
from stim_tracker.tracker import DEFAULTS, Tracker, TrackerParams, plan_inputs
from tgi_planner.boids import BoidsFollowers, BoidsParams
from tgi_planner.factory import FOLLOWER_DEFAULTS
from tgi_planner.plan import round_of


def test_a_slow_separating_follower_gets_a_strong_accelerate_pulse():
    values = FOLLOWER_DEFAULTS.load()
    boids = from_values(BoidsParams, values, dt=1.0 / values["control_rate"])
    tracker_params = from_values(TrackerParams, DEFAULTS.load())
    # follower 3 faces away from follower 4, 5 cm behind it, and stands still
    state = swarm([(3, 1.0, 1.0), (4, 1.05, 1.0)])
    state.heading[:] = state.moving_direction[:] = math.pi
    state.speed[:] = 0.0
    (plan,) = BoidsFollowers([3], 0, boids).plan(state)
    tracker = Tracker(tracker_params, [3])
    for plan_input in plan_inputs(round_of([plan], state.stamp, "world"), 0.0):
        tracker.update_plan(plan_input)
    pulse = tracker.decide(3, state, 0.0, 0.0)
    assert pulse is not None and pulse.kind is StimulusKind.ACCELERATE
    assert pulse.amplitude >= 2.0 * tracker_params.min_accel_amplitude
