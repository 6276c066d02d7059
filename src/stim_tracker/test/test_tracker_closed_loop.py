"""The tracker closing the loop on arena_sim's headless engine, without ROS: one insect steered
through waypoints that need left turns, right turns and acceleration.

Stated tolerance and time: each waypoint within 0.15 m, each within 150 s of simulated time,
on the open field; the insect walks and rests freely in between, as the model says.
"""

from __future__ import annotations

import math

import numpy as np
import yaml

from cyborg_common.contract import StimulusKind
from cyborg_test_common.arena_factory import CONFIG, engine
from stim_tracker.tracker import PlanInput, Tracker, TrackerParams

WAYPOINTS = [
    (2.5, 1.75),
    (2.5, 2.75),
    (1.2, 2.75),
    (1.2, 1.0),
    (2.6, 1.0),
]  # a left loop, then a right turn
TOLERANCE, TIME_PER_WAYPOINT, GO_TO_GOAL = 0.15, 150.0, 3


def tracker_params() -> TrackerParams:
    doc = yaml.safe_load((CONFIG / "stim_tracker.yaml").read_text())["stim_tracker"][
        "ros__parameters"
    ]
    return TrackerParams(**{k: float(v) for k, v in doc["tracker"].items()})


def steer_through(seed: int):
    e = engine(1, seed=seed, name="open_field")
    e.place(0, 1.5, 1.75, 0.0)
    tracker = Tracker(tracker_params(), [0])
    reached, k, t_start = [], 0, 0.0
    while k < len(WAYPOINTS) and e.t - t_start < TIME_PER_WAYPOINT:
        goal = np.array(WAYPOINTS[k])
        if np.hypot(*(e.pos[0] - goal)) <= TOLERANCE:
            reached.append(e.t - t_start)
            k, t_start = k + 1, e.t
            continue
        if round(e.t / e.dt) % 2 == 0:  # 10 Hz tracker on a 20 Hz engine
            to_goal = goal - e.pos[0]
            tracker.update_plan(
                PlanInput(0, GO_TO_GOAL, math.atan2(to_goal[1], to_goal[0]), tuple(goal), e.t)
            )
            for p in tracker.step(e.truth(), e.t, e.t):
                e.apply_stimulus(
                    p.cyborg_id, int(p.kind), p.amplitude, p.duration, p.pulse_frequency
                )
        e.step()
    return reached, tracker.counters[0]


def test_tracker_steers_an_insect_through_waypoints_both_ways():
    results = [steer_through(seed) for seed in range(5)]
    complete = [r for r, _ in results if len(r) == len(WAYPOINTS)]
    assert len(complete) >= 4, [len(r) for r, _ in results]  # individual variability: one may fail
    counters = [c for _, c in results]
    assert all(
        c.pulses[StimulusKind.LEFT] > 0
        and c.pulses[StimulusKind.RIGHT] > 0
        and c.pulses[StimulusKind.ACCELERATE] > 0
        for c in counters
    )
