"""Parameters of the conventional controller for planner tests: a goal region of 0.3 m, a 0.1 m
arrival tolerance, stall recovery after 10 s without 5 cm of progress, at a 10 Hz control rate."""

from __future__ import annotations

import math

from tgi_planner.conventional import GoalParams

GOAL_PARAMS = GoalParams(
    goal_radius=0.3,
    arrival_tolerance=0.1,
    speed_gain=1.0,
    stall_window=10.0,
    stall_progress=0.05,
    escape_angle=math.pi / 2,
    escape_duration=5.0,
    stall_radius=0.3,
    max_escalations=3,
    dt=0.1,
)
