"""The output every planner produces: one Plan per cyborg per control tick, and a planner's
round of them as cyborg_msgs/PlanRound carries it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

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


def moves(v_des: np.ndarray) -> np.ndarray:
    """Whether each V_des (m/s, over the last axis: (2,) or (k, 2)) gives a direction to steer
    in: finite, and at least MIN_DESIRED_SPEED."""
    return np.isfinite(v_des).all(axis=-1) & (
        np.hypot(v_des[..., 0], v_des[..., 1]) >= MIN_DESIRED_SPEED
    )


def steer(
    cyborg_id: int,
    mode: PlanMode,
    algorithm: str,
    q_i: np.ndarray,
    v_des: np.ndarray,
    dt: float,
    **fields,
) -> Plan:
    """A plan with desired motion V_des from q_i (HOLD if V_des vanishes: no direction to steer):
    :func:`steer_rows` of one row."""
    count = fields.pop("weighted_neighbour_count", 0.0)
    one = {name: [value] for name, value in fields.items()}
    return steer_rows([cyborg_id], mode, algorithm, q_i[None], v_des[None], dt, [count], **one)[0]


def steer_rows(
    cyborg_ids: Sequence[int],
    mode: PlanMode,
    algorithm: str,
    q: np.ndarray,
    v_des: np.ndarray,
    dt: float,
    weighted_neighbour_count: Sequence[float],
    **columns: Sequence[Any],
) -> list[Plan]:
    """A plan for each of ``cyborg_ids`` with desired motion ``v_des`` (k, 2) from ``q`` (k, 2),
    each row's further fields the k-th of each of ``columns``; HOLD, keeping only its
    ``weighted_neighbour_count``, for a row whose V_des vanishes (:func:`moves`)."""
    steered = moves(v_des).tolist()
    velocity, position = v_des.tolist(), (q + v_des * dt).tolist()
    plans = []
    for k, cyborg_id in enumerate(cyborg_ids):
        m = weighted_neighbour_count[k]
        if not steered[k]:
            plans.append(Plan(cyborg_id, PlanMode.HOLD, algorithm, weighted_neighbour_count=m))
            continue
        plans.append(
            Plan(
                cyborg_id,
                mode,
                algorithm,
                weighted_neighbour_count=m,
                desired_velocity=tuple(velocity[k]),
                desired_position=tuple(position[k]),
                **{name: column[k] for name, column in columns.items()},
            )
        )
    return plans


def round_of(plans: Sequence[Plan], stamp: float, frame_id: str) -> PlanRound:
    """A planner's round of ``plans``, made on the swarm state of ``stamp`` (s) in ``frame_id``,
    as cyborg_msgs/PlanRound carries it. ValueError for no plans or plans of several algorithms
    (a round is one planner's)."""
    algorithms = {plan.algorithm for plan in plans}
    if len(algorithms) != 1:
        raise ValueError(f"a round is one algorithm's plans, got {sorted(algorithms) or 'none'}")

    def row(plan: Plan) -> tuple[float, ...]:
        q_des, v_des = plan.desired_position, plan.desired_velocity
        if q_des is None or v_des is None:
            q_des = v_des = (0.0, 0.0)
        return (
            plan.cyborg_id,
            int(plan.mode),
            plan.weighted_neighbour_count,
            plan.target_sector,
            plan.target_cyborg_id,
            *plan.message_target,
            plan.message_orientation,
            *q_des,
            *v_des,
        )

    # one conversion of every row, then each column in its message type
    table = np.array([row(plan) for plan in plans], np.float64).reshape(len(plans), 12)
    head = table[:, :5]  # the integer columns and m_i
    return PlanRound(
        stamp,
        frame_id,
        algorithms.pop(),
        cyborg_id=head[:, 0].astype(np.uint16),
        mode=head[:, 1].astype(np.uint8),
        weighted_neighbour_count=head[:, 2].astype(np.float32),
        target_sector=head[:, 3].astype(np.int16),
        target_cyborg_id=head[:, 4].astype(np.int32),
        target_x=table[:, 5].copy(),
        target_y=table[:, 6].copy(),
        desired_orientation=table[:, 7].copy(),
        desired_x=table[:, 8].copy(),
        desired_y=table[:, 9].copy(),
        desired_vx=table[:, 10].copy(),
        desired_vy=table[:, 11].copy(),
    )
