"""Individual control, the baseline of the paper's control-input comparison.

The conventional per-cyborg control: every follower is steered toward the goal point and holds
once arrived, exactly as the leader is without stall recovery (:class:`~.leader.Arrival`). It
uses no neighbour information at all.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cyborg_common.swarm_state import SwarmArrays

from .leader import Arrival, check_arrival, go_to
from cyborg_common.contract import PlanMode

from .plan import Plan

ALGORITHM = "individual"


@dataclass(frozen=True)
class IndividualParams:
    goal_radius: float        # m
    arrival_tolerance: float  # m, as the leader's
    speed_gain: float         # 1/s
    dt: float                 # s

    def __post_init__(self) -> None:
        check_arrival(self.arrival_tolerance, self.goal_radius, "individual")
        if not (self.speed_gain > 0 and self.dt > 0):
            raise ValueError("individual parameters: speed_gain and dt must be > 0")


class IndividualFollower:
    def __init__(self, cyborg_id: int, params: IndividualParams, goal: tuple[float, float]):
        self.cyborg_id = cyborg_id
        self.params = params
        self.goal = np.asarray(goal, dtype=float)
        self.arrival = Arrival(params.arrival_tolerance, params.goal_radius)

    def plan(self, state: SwarmArrays) -> Plan:
        i = state.index_of(self.cyborg_id)
        if i is None or not state.tracked[i]:
            return Plan(self.cyborg_id, PlanMode.HOLD, ALGORITHM)
        p = self.params
        return go_to(self.cyborg_id, ALGORITHM, state.positions[i], self.goal, p.speed_gain, p.dt, self.arrival)
