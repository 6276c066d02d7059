"""Trajectory tracking: from each cyborg's motion plan and state to left, right or accelerate
pulses (the paper's "trajectory tracking" block; the algorithm is in this package's README).

Pure Python and numpy (no rclpy). Time is passed in (s, the node's clock).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

from cyborg_common.config import Defaults
from cyborg_common.contract import MAX_AMPLITUDE_V, STEERED_MODES, StimulusKind
from cyborg_common.duty import DutyWindow
from cyborg_common.parameter import (
    NON_NEGATIVE,
    POSITIVE,
    UNIT_INTERVAL,
    check_fields,
    fixed_changes,
    from_values,
    in_range,
    param,
)
from cyborg_common.plan_round import PlanRound
from cyborg_common.pulse import Pulse
from cyborg_common.swarm_state import SwarmArrays

DEFAULTS = Defaults("stim_tracker.yaml", "stim_tracker")


@dataclass(frozen=True)
class TrackerParams:
    """The tracker's thresholds, amplitudes, timing and (optional) hardware protection."""

    SECTION: ClassVar[str] = "tracker."

    theta_threshold: float = param(
        "rad: steer (left/right) when |theta_i| >= it",
        in_range(0, math.pi, False, False),
        live=True,
    )
    v_threshold: float = param(
        "m/s: accelerate when v_i <= it and no steering is needed", NON_NEGATIVE, live=True
    )
    steer_amplitude: float = param(
        "V of a steering pulse (capped at max_amplitude)", POSITIVE, live=True
    )
    accel_gain: float = param(
        "V/m: accelerate amplitude per m of distance to the target", NON_NEGATIVE, live=True
    )
    min_accel_amplitude: float = param(
        "V: an accelerate pulse weaker than it is not sent (the insect would not feel it)",
        NON_NEGATIVE,
        live=True,
    )
    max_amplitude: float = param(
        f"V, highest amplitude of any pulse (at most {MAX_AMPLITUDE_V})",
        in_range(0, MAX_AMPLITUDE_V, closed_low=False),
    )
    pulse_duration: float = param("s of one pulse train", POSITIVE)
    pulse_frequency: float = param("Hz, pulse frequency within a train", POSITIVE)
    hardware_protection: bool = param(
        "our addition, not the paper's: with it, refractory and duty_limit also gate pulses"
    )
    refractory: float = param(
        "s after a pulse ends before the next may start (hardware_protection)", NON_NEGATIVE
    )
    duty_limit: float = param(
        "share of duty_window a cyborg may be stimulated (hardware_protection)", UNIT_INTERVAL
    )
    duty_window: float = param("s over which duty_limit holds", POSITIVE)
    state_timeout: float = param(
        "s: a state (or a pose in it) older than this gets no stimulus", POSITIVE
    )
    plan_timeout: float = param("s: a plan older than this gets no stimulus", POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.hardware_protection and self.pulse_duration > self.duty_limit * self.duty_window:
            raise ValueError(
                "one tracker.pulse_duration must fit within tracker.duty_limit * "
                "tracker.duty_window"
            )


class PlanInput(NamedTuple):
    """The part of one cyborg's plan (an entry of a cyborg_msgs/PlanRound) the tracker uses (a
    tuple: a round makes one per cyborg at the control rate)."""

    cyborg_id: int
    mode: int
    desired_orientation: float  # rad, angle of o_des
    target_position: tuple[float, float]  # m, p_target (or p_goal)
    received: float  # s, tracker clock


def plan_inputs(plans: PlanRound, received: float) -> list[PlanInput]:
    """What the tracker takes of a planning round received at ``received`` (s)."""
    columns = plans.cyborg_id, plans.mode, plans.desired_orientation, plans.target_x, plans.target_y
    return [
        PlanInput(cid, mode, o, (x, y), received)
        for cid, mode, o, x, y in zip(*(c.tolist() for c in columns), strict=True)
    ]


class RoundDecision(NamedTuple):
    """What the tracker makes of a planning round."""

    pulses: list[Pulse]  # to send now, in the round's order
    dropped: list[int]  # cyborgs whose plan had a non-finite orientation or target


@dataclass
class CyborgCounters:
    """One cyborg's pulses by kind and its stimulated time."""

    pulses: dict[StimulusKind, int] = field(default_factory=lambda: {k: 0 for k in StimulusKind})
    stimulated_time: float = 0.0  # s, sum of pulse durations
    last_stimulus: float = -math.inf  # s, start of the last pulse


def heading_error(desired: float, moving_direction: float) -> float:
    """theta_i: signed angle (rad, in (-pi, pi]) from the moving direction to o_des; positive
    means the desired direction is to the left (counter-clockwise).
    """
    theta = math.remainder(desired - moving_direction, 2 * math.pi)
    return math.pi if theta == -math.pi else theta


class Tracker:
    """The trajectory tracker of a whole swarm (the algorithm: this package's README)."""

    def __init__(self, params: TrackerParams, cyborg_ids: list[int]):
        self.params = params
        self.plans: dict[int, PlanInput] = {}
        self.counters = {i: CyborgCounters() for i in cyborg_ids}
        self._busy_until = {i: -math.inf for i in cyborg_ids}  # s: pulse end (+ refractory)
        self.duty = {i: DutyWindow(params.duty_window) for i in cyborg_ids}
        self.started: float | None = None  # s, first step: the start of the autonomy accounting

    def retune(self, params: TrackerParams) -> None:
        """Decide with ``params`` from the next round on: the thresholds and amplitudes (within
        max_amplitude, and the radio's safety limits after it); the rest cannot change."""
        fixed = fixed_changes(self.params, params)
        if fixed:
            raise ValueError(f"{', '.join(fixed)} cannot change while running")
        self.params = params

    def update_plan(self, plan: PlanInput) -> bool:
        """Keep the newest plan of a cyborg of the swarm (others are ignored); False for a plan
        with a non-finite orientation or target, which is dropped."""
        if not all(map(math.isfinite, (plan.desired_orientation, *plan.target_position))):
            return False
        if plan.cyborg_id in self.counters:
            self.plans[plan.cyborg_id] = plan
        return True

    def decide(
        self, cyborg_id: int, state: SwarmArrays | None, state_received: float, now: float
    ) -> Pulse | None:
        """The pulse to send now for one cyborg, on the newest state (received at
        ``state_received``) and its newest plan; None when it gets none."""
        return self.decide_rows([cyborg_id], state, state_received, now)[0]

    def decide_rows(
        self,
        cyborg_ids: Sequence[int],
        state: SwarmArrays | None,
        state_received: float,
        now: float,
    ) -> list[Pulse | None]:
        """:meth:`decide` for each of ``cyborg_ids`` in turn (a pulse recorded before the next
        is decided), the state's rows looked up once."""
        if self.started is None:
            self.started = now
        p = self.params
        if state is None or now - state_received > p.state_timeout:
            return [None] * len(cyborg_ids)
        rows = state.rows_of(cyborg_ids).tolist()
        # 1. never on stale data
        stale = state.stamp - state.last_valid_pose_time > p.state_timeout
        fresh = (state.tracked & ~stale).tolist()
        decided: list[Pulse | None] = []
        for cid, k in zip(cyborg_ids, rows, strict=True):
            pulse = None
            if k >= 0 and fresh[k] and cid in self.counters:
                pulse = self._decide(cid, state, k, now)
                if pulse is not None:
                    self._record(pulse, now)
            decided.append(pulse)
        return decided

    def decide_round(
        self,
        plans: Sequence[PlanInput],
        state: SwarmArrays | None,
        state_received: float,
        now: float,
    ) -> RoundDecision:
        """A planning round as it arrives: its plans kept (:meth:`update_plan`), then the pulse
        of each cyborg it planned (:meth:`decide`), so a round is acted on at once."""
        dropped = [plan.cyborg_id for plan in plans if not self.update_plan(plan)]
        ids = [plan.cyborg_id for plan in plans if plan.cyborg_id not in dropped]
        decided = self.decide_rows(ids, state, state_received, now) if ids else []
        return RoundDecision([pulse for pulse in decided if pulse is not None], dropped)

    def step(self, state: SwarmArrays | None, state_received: float, now: float) -> list[Pulse]:
        """The pulses to send now for every cyborg of ``state`` (:meth:`decide` for each)."""
        if state is None:
            return []
        decided = self.decide_rows(state.id.tolist(), state, state_received, now)
        return [pulse for pulse in decided if pulse is not None]

    def _decide(self, cid: int, state: SwarmArrays, k: int, now: float) -> Pulse | None:
        """The pulse for ``cid`` at row ``k`` of a state whose pose of it is fresh."""
        p = self.params
        # 2. a fresh plan with a desired motion
        plan = self.plans.get(cid)
        if plan is None or now - plan.received > p.plan_timeout or plan.mode not in STEERED_MODES:
            return None
        # 3. a backpack runs one pulse train at a time: none while one runs
        if now < self._busy_until[cid]:
            return None
        # 4. only with hardware protection (not in the paper): refractory time and duty limit
        if (
            p.hardware_protection
            and self.duty[cid].used(now) + p.pulse_duration > p.duty_limit * p.duty_window + 1e-9
        ):
            return None
        theta = heading_error(plan.desired_orientation, float(state.moving_direction[k]))
        v = float(state.speed[k])
        # 5. steer when the heading error reaches the threshold
        if abs(theta) >= p.theta_threshold:
            return Pulse(
                cid,
                StimulusKind.LEFT if theta > 0 else StimulusKind.RIGHT,
                min(p.steer_amplitude, p.max_amplitude),
                p.pulse_duration,
                p.pulse_frequency,
                theta,
                v,
            )
        # 6. otherwise accelerate when slow, in proportion to the distance to the target
        if v <= p.v_threshold:
            d = math.hypot(
                plan.target_position[0] - state.x[k], plan.target_position[1] - state.y[k]
            )
            amplitude = min(p.accel_gain * d, p.max_amplitude)
            if amplitude <= 0.0 or amplitude < p.min_accel_amplitude:
                return None  # near its target: a pulse it cannot feel is no stimulus
            return Pulse(
                cid,
                StimulusKind.ACCELERATE,
                amplitude,
                p.pulse_duration,
                p.pulse_frequency,
                theta,
                v,
            )
        return None

    def _record(self, pulse: Pulse, now: float) -> None:
        c = self.counters[pulse.cyborg_id]
        c.pulses[pulse.kind] += 1
        c.stimulated_time += pulse.duration
        c.last_stimulus = now
        refractory = self.params.refractory if self.params.hardware_protection else 0.0
        self._busy_until[pulse.cyborg_id] = now + pulse.duration + refractory
        self.duty[pulse.cyborg_id].add(now, pulse.duration)

    def planner_silent(self, cid: int, now: float) -> bool:
        """Whether ``cid`` has no plan fresher than ``plan_timeout``: its planner went silent (or
        never spoke)."""
        plan = self.plans.get(cid)
        return plan is None or now - plan.received > self.params.plan_timeout

    def autonomy(self, cid: int, now: float) -> float:
        """Degree of autonomy so far: share of the time since the first step without stimulation."""
        if self.started is None or now <= self.started:
            return 1.0
        return max(0.0, 1.0 - self.counters[cid].stimulated_time / (now - self.started))


def tracker_from_values(values: dict, cyborg_ids: list[int]) -> Tracker:
    """The tracker from the node's parameter values (``tracker.*``); ValueError names a bad one."""
    return Tracker(from_values(TrackerParams, values), cyborg_ids)
