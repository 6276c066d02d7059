"""The output every planner produces: one Plan per cyborg per control tick."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cyborg_common.contract import PlanMode

# Below this |V_des| (m/s) there is no direction to steer in.
MIN_DESIRED_SPEED = 1e-9


@dataclass(frozen=True)
class Plan:
    """One cyborg's plan for one control tick (a cyborg_msgs/MotionPlan)."""

    cyborg_id: int
    mode: PlanMode
    algorithm: str
    weighted_neighbour_count: float = 0.0  # m_i
    target_sector: int = -1
    target_cyborg_id: int = -1
    target_position: tuple[float, float] | None = None  # m
    desired_velocity: tuple[float, float] | None = None  # m/s, V_des
    desired_position: tuple[float, float] | None = None  # m, q_des = q_i + V_des dt

    @property
    def desired_orientation(self) -> tuple[float, float] | None:
        """o_des = V_des / |V_des| (unit vector), or None without desired motion."""
        if self.desired_velocity is None:
            return None
        vx, vy = self.desired_velocity
        n = math.hypot(vx, vy)
        return (vx / n, vy / n)

    @property
    def message_orientation(self) -> float:
        """MotionPlan.desired_orientation (rad): the angle of o_des, 0 without desired motion."""
        heading = self.desired_heading
        return 0.0 if heading is None else heading

    @property
    def message_target(self) -> tuple[float, float]:
        """MotionPlan.target_position (m): p_target or p_goal, the origin when there is none."""
        return (0.0, 0.0) if self.target_position is None else self.target_position

    @property
    def desired_heading(self) -> float | None:
        """Angle of o_des (rad), or None."""
        if self.desired_velocity is None:
            return None
        return math.atan2(self.desired_velocity[1], self.desired_velocity[0])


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
