"""The output every planner produces: one Plan per cyborg per control tick, and a planner's
round of them as cyborg_msgs/PlanRound carries it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.plan_round import PlanRound

# Below this |V_des| (m/s) there is no direction to steer in.
MIN_DESIRED_SPEED = 1e-9


@dataclass(frozen=True)
class Plan:
    """One cyborg's plan for one control tick (an entry of a cyborg_msgs/PlanRound)."""

    cyborg_id: int
    mode: PlanMode
    algorithm: str
    weighted_neighbour_count: float = 0.0  # m_i
    target_sector: int = -1
    target_cyborg_id: int = -1
    target_position: tuple[float, float] | None = None  # m
    desired_velocity: tuple[float, float] | None = None  # m/s, V_des
    desired_position: tuple[float, float] | None = None  # m, q_des = q_i + V_des dt
    # m/s, k_m f_m: the attraction alone (the paper's eq. 5: o_des = phi(f_m)), when V_des adds
    # other terms (TGI's repulsion); None (or zero): o_des is V_des's direction
    attraction: tuple[float, float] | None = None

    @property
    def desired_orientation(self) -> tuple[float, float] | None:
        """o_des = f_m / |f_m| (unit vector; f_m is V_des unless the plan says otherwise), or
        None without desired motion."""
        heading = self.desired_heading
        return None if heading is None else (math.cos(heading), math.sin(heading))

    @property
    def message_orientation(self) -> float:
        """PlanRound.desired_orientation (rad): the angle of o_des, 0 without desired motion."""
        heading = self.desired_heading
        return 0.0 if heading is None else heading

    @property
    def message_target(self) -> tuple[float, float]:
        """PlanRound.target_x, target_y (m): p_target or p_goal, the origin when there is none."""
        return (0.0, 0.0) if self.target_position is None else self.target_position

    @property
    def desired_heading(self) -> float | None:
        """Angle of o_des (rad), or None."""
        if self.desired_velocity is None:
            return None
        a = self.attraction
        fx, fy = a if a and math.hypot(*a) >= MIN_DESIRED_SPEED else self.desired_velocity
        return math.atan2(fy, fx)


def steer(
    cyborg_id: int,
    mode: PlanMode,
    algorithm: str,
    q_i: np.ndarray,
    v_des: np.ndarray,
    dt: float,
    **fields,
) -> Plan:
    """A plan with desired motion V_des from q_i (HOLD if V_des vanishes: no direction to steer)."""
    if not np.all(np.isfinite(v_des)) or float(np.hypot(*v_des)) < MIN_DESIRED_SPEED:
        return Plan(
            cyborg_id,
            PlanMode.HOLD,
            algorithm,
            **{k: v for k, v in fields.items() if k == "weighted_neighbour_count"},
        )
    q_des = q_i + v_des * dt
    return Plan(
        cyborg_id,
        mode,
        algorithm,
        desired_velocity=(float(v_des[0]), float(v_des[1])),
        desired_position=(float(q_des[0]), float(q_des[1])),
        **fields,
    )


def round_of(plans: Sequence[Plan], stamp: float, frame_id: str) -> PlanRound:
    """A planner's round of ``plans``, made on the swarm state of ``stamp`` (s) in ``frame_id``,
    as cyborg_msgs/PlanRound carries it. ValueError for no plans or plans of several algorithms
    (a round is one planner's)."""
    algorithms = {plan.algorithm for plan in plans}
    if len(algorithms) != 1:
        raise ValueError(f"a round is one algorithm's plans, got {sorted(algorithms) or 'none'}")

    def column(value, dtype) -> np.ndarray:
        return np.array([value(plan) for plan in plans], dtype)

    def desired(plan: Plan) -> tuple[float, float, float, float]:
        if plan.desired_velocity is None or plan.desired_position is None:
            return (0.0, 0.0, 0.0, 0.0)
        return (*plan.desired_position, *plan.desired_velocity)

    motion = column(desired, np.float64).reshape(len(plans), 4)
    target = column(lambda p: p.message_target, np.float64).reshape(len(plans), 2)
    return PlanRound(
        stamp,
        frame_id,
        algorithms.pop(),
        cyborg_id=column(lambda p: p.cyborg_id, np.uint16),
        mode=column(lambda p: int(p.mode), np.uint8),
        weighted_neighbour_count=column(lambda p: p.weighted_neighbour_count, np.float32),
        target_sector=column(lambda p: p.target_sector, np.int16),
        target_cyborg_id=column(lambda p: p.target_cyborg_id, np.int32),
        target_x=target[:, 0],
        target_y=target[:, 1],
        desired_orientation=column(lambda p: p.message_orientation, np.float64),
        desired_x=motion[:, 0],
        desired_y=motion[:, 1],
        desired_vx=motion[:, 2],
        desired_vy=motion[:, 3],
    )
