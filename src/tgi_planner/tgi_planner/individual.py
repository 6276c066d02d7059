"""Individual control, the baseline of the paper's control-input comparison.

The conventional per-cyborg control: every follower is steered toward the goal point and holds
once arrived, exactly as the leader is without stall recovery (:class:`~.leader.Arrival`). It
uses no neighbour information at all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.parameter import check_fields
from cyborg_common.swarm_state import SwarmArrays

from .leader import (
    Arrival,
    arrival_tolerance_param,
    check_arrival,
    go_to,
    goal_radius_param,
    speed_gain_param,
)
from .plan import Plan

ALGORITHM = "individual"


@dataclass(frozen=True)
class IndividualParams:
    """Individual control's goal and gain."""

    goal_radius: float = goal_radius_param()
    arrival_tolerance: float = arrival_tolerance_param()
    speed_gain: float = speed_gain_param()
    dt: float  # s, q_des = q + V_des dt: one control period

    def __post_init__(self) -> None:
        check_fields(self)
        check_arrival(self.arrival_tolerance, self.goal_radius)
        if not self.dt > 0:
            raise ValueError(f"the control period dt must be > 0 s, got {self.dt}")


class IndividualFollower:
    """One follower driven to the goal on its own, as the leader is."""

    def __init__(self, cyborg_id: int, params: IndividualParams, goal: tuple[float, float]):
        self.cyborg_id = cyborg_id
        self.params = params
        self.goal = np.asarray(goal, dtype=float)
        self.arrival = Arrival(params.arrival_tolerance, params.goal_radius)

    def plan(self, state: SwarmArrays) -> Plan:
        """This follower's plan on ``state``."""
        i = state.index_of(self.cyborg_id)
        if i is None or not state.tracked[i]:
            return Plan(self.cyborg_id, PlanMode.HOLD, ALGORITHM)
        p = self.params
        return go_to(
            self.cyborg_id,
            ALGORITHM,
            state.positions[i],
            self.goal,
            p.speed_gain,
            p.dt,
            self.arrival,
        )
