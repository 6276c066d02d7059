"""The conventional controller: one cyborg driven to a goal it knows, negotiating obstacles by
turning away when its progress stalls. The TGI leader and every cyborg under individual control
(the paper's baseline, its ref. 18) use it, with the same parameters.

After Tran-Ngoc et al., "Intelligent insect-computer hybrid robot" (Adv. Intell. Syst. 2023):
the cyborg is steered straight at the goal; when its distance to the goal has not shrunk by
``stall_progress`` over the last ``stall_window`` seconds it is stuck (a rock, a wall, a hill it
cannot climb), so it is steered ``escape_angle`` away from the goal direction for
``escape_duration``, and then retries. The controller knows nothing of the obstacles, only its
own track: an escape turns the insect along the obstacle, and the insect's own wall following
(its antennae on the surface) carries it round. A stall within ``stall_radius`` of the last one
is the same obstacle, wider than one escape: the next escape keeps the side and lasts twice as
long (a bug algorithm's boundary following, in doublings), and after ``max_escalations`` on one
side it tries the other side from the first duration. A hill it can climb is no stall (its
progress uphill is slower, not nil), so it is not stimulated off hills it walks over.

It is driven to the goal point (the paper's f_m = p_goal - q_0) for as long as the trial runs:
the paper gives no stopping rule, and "the leader i = 0 is driven to the goal position". Inside
the goal region (``goal_radius``) there is no obstacle left to negotiate, so no stall counts
there and no escape leads it away. ``arrival_tolerance`` > 0 is our addition (off in the paper
profile): the cyborg then holds, unstimulated, once within that distance of the goal point, for
as long as it stays inside the goal region. While the cyborg is untracked it holds.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from cyborg_common.contract import PlanMode
from cyborg_common.parameter import NON_NEGATIVE, POSITIVE, at_least, check_fields, in_range, param
from cyborg_common.swarm_state import SwarmArrays

from .plan import Plan, steer

LEADER = "leader"  # the plans' algorithm name for the TGI leader


class Arrival:
    """Arrive at the goal point, then stay: steered until within ``tolerance`` (m) of the goal, held
    from then on until the cyborg leaves the goal region of ``radius`` (m). The gap between the two
    keeps an insect resting inside the region from being stimulated on and off. A ``tolerance``
    of 0 never holds: the cyborg is steered to the goal point throughout (the paper's profile).
    """

    def __init__(self, tolerance: float, radius: float):
        self.tolerance, self.radius = tolerance, radius
        self.arrived = False

    def holds(self, distance: float) -> bool:
        """Whether a cyborg ``distance`` m from the goal holds now."""
        if self.tolerance > 0 and distance <= self.tolerance:
            self.arrived = True
        elif distance > self.radius:
            self.arrived = False
        return self.arrived


def goal_radius_param() -> float:
    """The goal.radius field of a goal-driven planner's parameters."""
    return param(
        "m, radius of the goal region: no stall escapes inside it (an arrived cyborg holds inside "
        "it if goal.arrival_tolerance > 0)",
        POSITIVE,
        name="goal.radius",
    )


def arrival_tolerance_param() -> float:
    """The goal.arrival_tolerance field (in [0, goal.radius], checked by :func:`check_arrival`)."""
    return param(
        "m, a goal-driven cyborg holds once this close to the goal point, while inside the goal "
        "region; 0: never holds, it is steered to the goal point throughout (the paper's profile)",
        NON_NEGATIVE,
        name="goal.arrival_tolerance",
    )


def speed_gain_param() -> float:
    """The goal.speed_gain field."""
    return param("1/s, V_des = speed_gain * (p_goal - q)", POSITIVE, name="goal.speed_gain")


def check_arrival(arrival_tolerance: float, goal_radius: float) -> None:
    """The arrival tolerance lies within the goal region."""
    if not arrival_tolerance <= goal_radius:
        raise ValueError(
            f"parameter 'goal.arrival_tolerance' = {arrival_tolerance!r} is invalid: must be "
            f"<= goal.radius ({goal_radius:g} m)"
        )


@dataclass(frozen=True)
class GoalParams:
    """The conventional controller's goal region, gain and stall recovery."""

    SECTION: ClassVar[str] = "conventional."  # the stall recovery's; the goal's are named

    goal_radius: float = goal_radius_param()
    arrival_tolerance: float = arrival_tolerance_param()
    speed_gain: float = speed_gain_param()
    stall_window: float = param("s, how far back the cyborg's progress is measured", POSITIVE)
    stall_progress: float = param(
        "m, less progress toward the goal over the window is a stall", POSITIVE
    )
    escape_angle: float = param(
        "rad, how far from the goal direction an escape steers", in_range(0, math.pi, False)
    )
    escape_duration: float = param(
        "s, how long the first escape at an obstacle lasts before retrying the goal", POSITIVE
    )
    stall_radius: float = param(
        "m: a stall this close to the last one is at the same obstacle (the escape doubles)",
        POSITIVE,
    )
    max_escalations: int = param(
        "doublings of the escape on one side before trying the other side", at_least(1)
    )
    dt: float = field(
        kw_only=True
    )  # s, q_des = q + V_des dt: one control period, not a parameter of its own

    def __post_init__(self) -> None:
        check_fields(self)
        check_arrival(self.arrival_tolerance, self.goal_radius)
        if not self.dt > 0:
            raise ValueError(f"the control period dt must be > 0 s, got {self.dt}")


def go_to(
    cyborg_id: int,
    algorithm: str,
    q: np.ndarray,
    goal: np.ndarray,
    gain: float,
    dt: float,
    arrival: Arrival,
) -> Plan:
    """Straight at ``goal``, or HOLD once arrived."""
    target = (float(goal[0]), float(goal[1]))
    if arrival.holds(float(np.hypot(*(goal - q)))):
        return Plan(cyborg_id, PlanMode.HOLD, algorithm, target_position=target)
    return steer(
        cyborg_id, PlanMode.GO_TO_GOAL, algorithm, q, gain * (goal - q), dt, target_position=target
    )


class GoalPlanner:
    """The conventional controller of one cyborg (see the module docstring); ``algorithm`` names
    its plans ("leader" for TGI's leader, "individual" under individual control)."""

    def __init__(
        self, cyborg_id: int, params: GoalParams, goal: tuple[float, float], algorithm: str = LEADER
    ):
        self.cyborg_id = cyborg_id
        self.algorithm = algorithm
        self.params = params
        self.goal = np.asarray(goal, dtype=float)
        self.arrival = Arrival(params.arrival_tolerance, params.goal_radius)
        self._history: deque[tuple[float, float]] = deque()  # (t s, distance to goal m)
        self._escape_until = -math.inf
        self._escape_side = 1.0  # +1 left, -1 right
        self._stall_point: np.ndarray | None = None  # m, where the last stall was
        self._escalation = 0  # escapes so far at the same obstacle on this side
        self._last_t = -math.inf  # s, stamp of the last state planned on

    def set_goal(self, goal: tuple[float, float]) -> None:
        """Steer to a new goal point (m) from now on."""
        self.goal = np.asarray(goal, dtype=float)
        self.arrival.arrived = False
        self._history.clear()
        self._escape_until = -math.inf
        self._stall_point, self._escalation = None, 0

    @property
    def escape_side(self) -> float:
        """+1 if escapes turn left of the goal direction, -1 right."""
        return self._escape_side

    def plan(self, state: SwarmArrays) -> Plan:
        """The cyborg's plan on ``state``."""
        return GoalPlanners([self]).plan(state)[0]

    def plan_at(self, t: float, q: np.ndarray, distance: float) -> Plan:
        """The cyborg's plan on a state stamped ``t`` (s) in which it is tracked at ``q`` (m),
        ``distance`` (m) from its goal."""
        p = self.params
        if t < self._last_t:  # time went backwards (a replay restarted): start over
            self.set_goal(tuple(self.goal))
        self._last_t = t
        to_goal = self.goal - q
        if distance <= p.goal_radius:
            # At the goal there is no obstacle to negotiate: no stall, no escape away from it
            # (and only here can an arrived cyborg hold: go_to asks the arrival).
            self._history.clear()
            self._escape_until = -math.inf
            return go_to(
                self.cyborg_id, self.algorithm, q, self.goal, p.speed_gain, p.dt, self.arrival
            )
        if t >= self._escape_until:
            # Progress is measured only while going for the goal, so each retry gets a full window.
            self._record(t, distance)
            if not self._stalled(t):
                return go_to(
                    self.cyborg_id, self.algorithm, q, self.goal, p.speed_gain, p.dt, self.arrival
                )
            self._escape_until = t + self._next_escape(q)
            self._history.clear()
        angle = math.atan2(to_goal[1], to_goal[0]) + self._escape_side * p.escape_angle
        v_des = p.speed_gain * distance * np.array([math.cos(angle), math.sin(angle)])
        return steer(
            self.cyborg_id,
            PlanMode.GO_TO_GOAL,
            self.algorithm,
            q,
            v_des,
            p.dt,
            target_position=(float(self.goal[0]), float(self.goal[1])),
        )

    def _next_escape(self, q: np.ndarray) -> float:
        """s the escape from a stall at ``q`` lasts: doubled at the same obstacle, back to the
        first duration, on the other side, after ``max_escalations``."""
        p = self.params
        same = (
            self._stall_point is not None and np.hypot(*(q - self._stall_point)) <= p.stall_radius
        )
        self._escalation = self._escalation + 1 if same else 0
        if self._escalation >= p.max_escalations:
            self._escalation = 0
            self._escape_side = -self._escape_side
        self._stall_point = q.copy()
        return p.escape_duration * 2.0**self._escalation

    def _record(self, t: float, distance: float) -> None:
        self._history.append((t, distance))
        while len(self._history) > 1 and self._history[1][0] <= t - self.params.stall_window:
            self._history.popleft()

    def _stalled(self, t: float) -> bool:
        t0, d0 = self._history[0]
        return (
            t - t0 >= self.params.stall_window
            and d0 - self._history[-1][1] < self.params.stall_progress
        )


class GoalPlanners:
    """The conventional controllers of a set of cyborgs (individual control, or the leader
    alone), planned as one round: their rows of the state and their distances to their goals
    looked up together, then each decides (:meth:`GoalPlanner.plan_at`); one untracked or absent
    from the state holds."""

    def __init__(self, planners: list[GoalPlanner]):
        self.planners = planners
        self._ids = [planner.cyborg_id for planner in planners]

    def plan(self, state: SwarmArrays) -> list[Plan]:
        """Each planner's plan on ``state``."""
        rows = state.rows_of(self._ids)
        seen = rows >= 0
        seen[seen] = state.tracked[rows[seen]]
        at = rows[seen]
        q = np.column_stack((state.x[at], state.y[at]))
        goals = [p.goal for p, s in zip(self.planners, seen, strict=True) if s]
        to_goal = np.array(goals).reshape(-1, 2) - q
        found = zip(q, np.hypot(to_goal[:, 0], to_goal[:, 1]).tolist(), strict=True)
        return [
            planner.plan_at(state.stamp, *next(found))
            if seen[k]
            else Plan(planner.cyborg_id, PlanMode.HOLD, planner.algorithm)
            for k, planner in enumerate(self.planners)
        ]
