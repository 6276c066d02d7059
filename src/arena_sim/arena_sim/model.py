"""The insect model's parameters (population level) and each individual's draw from them.

Every value comes from ``config/arena_sim.yaml`` (``model.*``); the package README lists each
with its default and its source or reason. The same model drives every controller: nothing
here knows which algorithm sends the stimuli.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from cyborg_common.contract import MAX_AMPLITUDE_V


@dataclass(frozen=True)
class InsectModel:
    # body
    body_length_min: float        # m
    body_length_max: float        # m
    body_width: float             # m
    # free motion
    walk_speed_median: float      # m/s
    walk_speed_sigma: float       # log-normal sigma of the individual walking speed
    walk_speed_min: float         # m/s
    walk_speed_max: float         # m/s
    walk_bout_mean: float         # s
    rest_bout_mean: float         # s
    turn_noise: float             # rad/s, std of the correlated random turning
    turn_tau: float               # s, its correlation time
    max_turn_rate: float          # rad/s
    antenna_reach: float          # m beyond the head
    wall_follow_gain: float       # 1/s
    avoid_range: float            # m, centre distance at which a neighbour ahead is avoided
    avoid_cone: float             # rad, half-angle of "ahead"
    avoid_gain: float             # rad/s at contact
    avoid_slowdown: float         # speed factor when avoiding
    shelter_range: float          # m from a wall or rock: thigmotactic resting
    shelter_rest_factor: float    # rests that much longer, walks that much shorter, there
    # response to stimuli
    response_probability: float   # mean over individuals (Beta, concentration 20)
    latency_min: float            # s
    latency_max: float            # s
    turn_angle_min_deg: float     # individual mean turn of an antennal pulse, drawn in [min, max]
    turn_angle_max_deg: float
    turn_rate_min_deg_s: float    # individual turning speed during the response
    turn_rate_max_deg_s: float
    turn_angle_per_volt: float    # relative change of the turn per V above 1 V (negative: less turning)
    run_speed_per_volt: float     # relative change of the response speed per V above 1 V
    min_response_voltage: float   # V, below: no response
    accel_speed_min: float        # m/s, cercal response speed
    accel_speed_max: float
    accel_distance_min: float     # m, cercal response distance
    accel_distance_max: float
    response_avoidance: float     # factor on avoidance while responding (stimulation overrides instinct)
    max_amplitude: float          # V, the simulated backpack's own clamp
    # habituation
    habituation_tau: float        # s, recovery time constant
    habituation_half: float       # pulses in the recent window that halve the responsiveness above the floor
    habituation_floor: float      # responsiveness never drops below this
    # contacts and terrain hazards
    contact_margin: float         # m added to the bodies' radii for "in contact"
    entangle_rate_stimulated: float  # 1/s while a responding insect is in contact
    entangle_rate_free: float        # 1/s while a walking, unstimulated insect is in contact
    entangle_duration_median: float  # s
    entangle_duration_sigma: float   # log-normal sigma
    entangled_speed_factor: float
    entangle_refractory: float    # s after an entanglement ends in which the pair climbs off, not on
    uphill_slowdown: float        # speed factor 1 - k * uphill slope
    slope_drift: float            # m/s of downhill drift per unit slope
    overturn_slope: float         # slope above which overturns can happen
    overturn_rate_per_slope: float   # 1/s per unit slope above it
    collision_overturn_rate: float   # 1/s while a responding insect is in contact with another
    wedge_rate: float             # 1/s while moving in contact with a rock
    wedge_free_probability: float  # a stimulus response frees a wedged insect with this probability
    wedge_self_free_rate: float   # 1/s
    recovery_self_mean: float     # s, overturned, alone
    recovery_aided_mean: float    # s, overturned, a neighbour within aid_range
    aid_range: float              # m, centre distance

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"model.{f.name} must be a finite number, got {v!r}")
        if not 0 < self.max_amplitude <= MAX_AMPLITUDE_V:
            raise ValueError(f"model.max_amplitude (the simulated backpack's clamp) must be in (0, {MAX_AMPLITUDE_V}] V")
        if not 0 < self.response_probability < 1:
            raise ValueError("model.response_probability must be in (0, 1): insects do not always respond")
        if not (self.body_length_min <= self.body_length_max and self.walk_speed_min <= self.walk_speed_max):
            raise ValueError("model ranges must have min <= max")


@dataclass(frozen=True)
class Individuals:
    """Per-insect parameters, each drawn once from the seeded generator."""

    length: np.ndarray            # m
    walk_speed: np.ndarray        # m/s
    response_probability: np.ndarray
    latency: np.ndarray           # s
    turn_angle: np.ndarray        # rad
    turn_rate: np.ndarray         # rad/s
    accel_speed: np.ndarray       # m/s
    accel_distance: np.ndarray    # m

    @classmethod
    def draw(cls, model: InsectModel, n: int, rng: np.random.Generator) -> "Individuals":
        m = model
        u = lambda lo, hi: rng.uniform(lo, hi, n)  # noqa: E731
        speed = np.clip(m.walk_speed_median * np.exp(rng.normal(0, m.walk_speed_sigma, n)),
                        m.walk_speed_min, m.walk_speed_max)
        k = 20.0  # Beta concentration: individuals differ, most respond most of the time
        p = rng.beta(m.response_probability * k, (1 - m.response_probability) * k, n)
        return cls(length=u(m.body_length_min, m.body_length_max), walk_speed=speed, response_probability=p,
                   latency=u(m.latency_min, m.latency_max),
                   turn_angle=np.radians(u(m.turn_angle_min_deg, m.turn_angle_max_deg)),
                   turn_rate=np.radians(u(m.turn_rate_min_deg_s, m.turn_rate_max_deg_s)),
                   accel_speed=u(m.accel_speed_min, m.accel_speed_max),
                   accel_distance=u(m.accel_distance_min, m.accel_distance_max))
