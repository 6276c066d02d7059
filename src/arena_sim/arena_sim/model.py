"""The insect model's parameters (population level) and each individual's draw from them.

Every value comes from ``config/arena_sim.yaml`` (``model.*``); the package README lists each
with its default and its source or reason. The same model drives every controller: nothing
here knows which algorithm sends the stimuli.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cyborg_common.contract import MAX_AMPLITUDE_V
from cyborg_common.parameter import FINITE, check_fields, in_range, param


@dataclass(frozen=True)
class InsectModel:
    """The population-level model; every field is the parameter model.<field> (sources: arena_sim
    README)."""

    SECTION: ClassVar[str] = "model."

    # body
    body_length_min: float = param("m, shortest body of the population", FINITE)
    body_length_max: float = param("m, longest body of the population", FINITE)
    body_width: float = param("m, body width", FINITE)
    # free motion
    walk_speed_median: float = param("m/s, median free walking speed of the population", FINITE)
    walk_speed_sigma: float = param("log-normal sigma of the individual walking speed", FINITE)
    walk_speed_min: float = param("m/s, slowest individual walking speed", FINITE)
    walk_speed_max: float = param("m/s, fastest individual walking speed", FINITE)
    walk_bout_mean: float = param("s, mean walking bout", FINITE)
    rest_bout_mean: float = param("s, mean resting bout", FINITE)
    turn_noise: float = param("rad/s, std of the correlated random turning", FINITE)
    turn_tau: float = param("s, correlation time of the random turning", FINITE)
    max_turn_rate: float = param("rad/s, fastest free turning", FINITE)
    antenna_reach: float = param("m beyond the head", FINITE)
    wall_follow_gain: float = param(
        "1/s, how fast the heading aligns with a wall felt by the antennae", FINITE
    )
    avoid_range: float = param("m, centre distance at which a neighbour ahead is avoided", FINITE)
    avoid_cone: float = param('rad, half-angle of "ahead"', FINITE)
    avoid_gain: float = param("rad/s at contact", FINITE)
    avoid_slowdown: float = param("speed factor while avoiding a neighbour ahead", FINITE)
    shelter_range: float = param("m from a wall or rock: thigmotactic resting", FINITE)
    shelter_rest_factor: float = param(
        "rests that much longer, walks that much shorter, there", FINITE
    )
    # response to stimuli
    response_probability: float = param(
        "mean response probability over individuals (Beta, concentration 20)",
        in_range(0, 1, False, False),
    )  # insects do not always respond
    latency_min: float = param("s, shortest latency from a pulse to its response", FINITE)
    latency_max: float = param("s, longest latency from a pulse to its response", FINITE)
    turn_angle_min_deg: float = param(
        "deg, smallest individual mean turn of an antennal pulse", FINITE
    )
    turn_angle_max_deg: float = param(
        "deg, largest individual mean turn of an antennal pulse", FINITE
    )
    turn_rate_min_deg_s: float = param(
        "deg/s, slowest individual turning speed during a response", FINITE
    )
    turn_rate_max_deg_s: float = param(
        "deg/s, fastest individual turning speed during a response", FINITE
    )
    turn_angle_per_volt: float = param(
        "relative change of the turn per V above 1 V (negative: less turning)", FINITE
    )
    run_speed_per_volt: float = param(
        "relative change of the response speed per V above 1 V", FINITE
    )
    min_response_voltage: float = param("V, below: no response", FINITE)
    accel_speed_min: float = param("m/s, slowest cercal response speed", FINITE)
    accel_speed_max: float = param("m/s, fastest cercal response speed", FINITE)
    accel_distance_min: float = param("m, shortest cercal response distance", FINITE)
    accel_distance_max: float = param("m, longest cercal response distance", FINITE)
    response_avoidance: float = param(
        "factor on avoidance while responding (stimulation overrides instinct)", FINITE
    )
    max_amplitude: float = param(
        "V, the simulated backpack's own clamp", in_range(0, MAX_AMPLITUDE_V, closed_low=False)
    )
    # habituation
    habituation_tau: float = param("s, recovery time constant", FINITE)
    habituation_half: float = param(
        "pulses in the recent window that halve the responsiveness above the floor", FINITE
    )
    habituation_floor: float = param("responsiveness never drops below this", FINITE)
    # contacts and terrain hazards
    contact_margin: float = param('m added to the bodies\' radii for "in contact"', FINITE)
    entangle_rate_stimulated: float = param(
        "1/s of entangling while a responding insect is in contact", FINITE
    )
    entangle_rate_free: float = param(
        "1/s of entangling while a walking, unstimulated insect is in contact", FINITE
    )
    entangle_duration_median: float = param("s, median duration of an entanglement", FINITE)
    entangle_duration_sigma: float = param("log-normal sigma of the entanglement duration", FINITE)
    entangled_speed_factor: float = param("speed factor while entangled", FINITE)
    entangle_refractory: float = param(
        "s after an entanglement ends in which the pair climbs off, not on", FINITE
    )
    climb_speed_loss: float = param(
        "share of the walking speed lost climbing, per unit sine of the uphill grade", FINITE
    )
    repose_angle_deg: float = param(
        "deg, the sand's angle of repose: no uphill progress, the sand slides, at and above it",
        FINITE,
    )
    sand_slip_exponent: float = param(
        "slip on sand = (tan grade / tan repose angle) ** this", FINITE
    )
    overturn_slope: float = param(
        "slope (rise per run) above which moving insects can overturn", FINITE
    )
    overturn_rate_per_slope: float = param(
        "1/s of overturning per unit slope above overturn_slope", FINITE
    )
    collision_overturn_rate: float = param(
        "1/s of overturning while a responding insect is in contact with another", FINITE
    )
    wedge_rate: float = param("1/s of wedging while moving in contact with a rock", FINITE)
    wedge_free_probability: float = param(
        "a stimulus response frees a wedged insect with this probability", FINITE
    )
    wedge_self_free_rate: float = param("1/s at which a wedged insect frees itself", FINITE)
    recovery_self_mean: float = param(
        "s, mean time an overturned insect takes to right itself alone", FINITE
    )
    recovery_aided_mean: float = param(
        "s, mean time an overturned insect takes with a neighbour within aid_range", FINITE
    )
    aid_range: float = param(
        "m, centre distance within which a neighbour aids an overturned insect", FINITE
    )

    def __post_init__(self) -> None:
        check_fields(self)
        if not (
            self.body_length_min <= self.body_length_max
            and self.walk_speed_min <= self.walk_speed_max
        ):
            raise ValueError("model ranges must have min <= max")


@dataclass(frozen=True)
class Individuals:
    """Per-insect parameters, each drawn once from the seeded generator."""

    length: np.ndarray  # m
    walk_speed: np.ndarray  # m/s
    response_probability: np.ndarray
    latency: np.ndarray  # s
    turn_angle: np.ndarray  # rad
    turn_rate: np.ndarray  # rad/s
    accel_speed: np.ndarray  # m/s
    accel_distance: np.ndarray  # m

    @classmethod
    def draw(cls, model: InsectModel, n: int, rng: np.random.Generator) -> "Individuals":
        """Each of ``n`` insects' parameters, drawn once from ``rng``."""
        m = model
        u = lambda lo, hi: rng.uniform(lo, hi, n)  # noqa: E731
        speed = np.clip(
            m.walk_speed_median * np.exp(rng.normal(0, m.walk_speed_sigma, n)),
            m.walk_speed_min,
            m.walk_speed_max,
        )
        k = 20.0  # Beta concentration: individuals differ, most respond most of the time
        p = rng.beta(m.response_probability * k, (1 - m.response_probability) * k, n)
        return cls(
            length=u(m.body_length_min, m.body_length_max),
            walk_speed=speed,
            response_probability=p,
            latency=u(m.latency_min, m.latency_max),
            turn_angle=np.radians(u(m.turn_angle_min_deg, m.turn_angle_max_deg)),
            turn_rate=np.radians(u(m.turn_rate_min_deg_s, m.turn_rate_max_deg_s)),
            accel_speed=u(m.accel_speed_min, m.accel_speed_max),
            accel_distance=u(m.accel_distance_min, m.accel_distance_max),
        )
