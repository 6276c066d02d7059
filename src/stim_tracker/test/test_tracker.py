"""stim_tracker's algorithm: every branch and boundary, pulses, limits, staleness (pure)."""

from __future__ import annotations

import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cyborg_common.contract import PlanMode, StimulusKind
from cyborg_test_common.swarm_factory import swarm
from stim_tracker.tracker import PlanInput, Tracker, TrackerParams, heading_error, plan_inputs
from tgi_planner.plan import Plan, round_of

P = TrackerParams(
    theta_threshold=1.0,
    v_threshold=0.02,
    steer_amplitude=2.0,
    accel_gain=2.0,
    min_accel_amplitude=1.0,
    max_amplitude=2.5,
    pulse_duration=0.5,
    pulse_frequency=50.0,
    hardware_protection=False,  # the paper profile
    refractory=0.3,
    duty_limit=0.6,
    duty_window=10.0,
    state_timeout=0.5,
    plan_timeout=0.5,
)
PROTECTED = TrackerParams(**{**P.__dict__, "hardware_protection": True})
MTC, HOLD, FREE, GOAL, FLOCK = 2, 0, 1, 3, 4


def decide(
    desired: float,
    moving: float,
    speed: float,
    mode: int = MTC,
    target=(1.0, 0.0),
    params=P,
    tracked: bool = True,
):
    t = Tracker(params, [3])
    t.update_plan(PlanInput(3, mode, desired, target, received=10.0))
    vx, vy = speed * math.cos(moving), speed * math.sin(moving)
    s = swarm([(3, 0.0, 0.0, moving, tracked, vx, vy)], stamp=10.0)
    s.moving_direction[0] = moving
    pulses = t.step(s, state_received=10.0, now=10.0)
    return pulses[0] if pulses else None


@pytest.mark.parametrize("mode", [HOLD, FREE])
def test_hold_and_free_motion_get_nothing(mode):
    assert decide(2.0, 0.0, 0.0, mode) is None


@pytest.mark.parametrize("mode", [MTC, GOAL, FLOCK])
def test_every_steered_mode_is_tracked(mode):
    assert decide(2.0, 0.0, 0.05, mode).kind is StimulusKind.LEFT


def test_theta_exactly_at_the_threshold_steers_just_below_does_not():
    assert decide(1.0, 0.0, 0.05).kind is StimulusKind.LEFT
    assert decide(-1.0, 0.0, 0.05).kind is StimulusKind.RIGHT
    assert decide(1.0 - 1e-9, 0.0, 0.05) is None  # aligned enough and fast enough: nothing
    assert decide(1.0 - 1e-9, 0.0, 0.0).kind is StimulusKind.ACCELERATE


def test_speed_exactly_at_the_threshold_accelerates_just_above_does_not():
    assert decide(0.0, 0.0, 0.02).kind is StimulusKind.ACCELERATE
    assert decide(0.0, 0.0, 0.02 + 1e-9) is None


@pytest.mark.parametrize(
    "desired_deg, moving_deg, kind",
    [
        (90, 0, StimulusKind.LEFT),
        (-90, 0, StimulusKind.RIGHT),  # first and fourth quadrants
        (150, 60, StimulusKind.LEFT),
        (-30, 60, StimulusKind.RIGHT),  # second
        (-120, 150, StimulusKind.LEFT),
        (60, 150, StimulusKind.RIGHT),  # third, across +-pi
        (170, -170, StimulusKind.RIGHT),
        (-170, 170, StimulusKind.LEFT),  # small errors across +-pi ...
        (120, -150, StimulusKind.RIGHT),
        (-120, 150, StimulusKind.LEFT),  # ... and larger ones
    ],
)
def test_left_and_right_in_all_quadrants_and_across_pi(desired_deg, moving_deg, kind):
    pulse = decide(
        math.radians(desired_deg),
        math.radians(moving_deg),
        0.05,
        params=TrackerParams(**{**P.__dict__, "theta_threshold": math.radians(15)}),
    )
    assert pulse.kind is kind
    assert pulse.heading_error == pytest.approx(
        math.remainder(math.radians(desired_deg - moving_deg), 2 * math.pi)
    )


def test_heading_error_convention():
    assert heading_error(math.pi / 2, 0.0) == pytest.approx(
        math.pi / 2
    )  # desired to the left: positive
    assert heading_error(math.pi, 0.0) == pytest.approx(math.pi)
    assert heading_error(0.0, math.pi) == pytest.approx(math.pi)  # exactly behind: +pi, a left turn


@pytest.mark.parametrize("distance, amplitude", [(0.5, 1.0), (0.6, 1.2), (1.25, 2.5), (5.0, 2.5)])
def test_accelerate_amplitude_is_proportional_to_the_distance_capped_at_2_5_volts(
    distance, amplitude
):
    assert decide(0.0, 0.0, 0.0, target=(distance, 0.0)).amplitude == pytest.approx(amplitude)


def test_a_cyborg_on_its_target_gets_no_zero_volt_pulse():
    assert decide(0.0, 0.0, 0.0, target=(0.0, 0.0)) is None


@pytest.mark.parametrize("distance", [0.05, 0.2, 0.49])
def test_no_accelerate_pulse_weaker_than_the_insect_can_feel(distance):
    assert decide(0.0, 0.0, 0.0, target=(distance, 0.0)) is None  # 2 V/m x d < 1 V


def test_without_a_minimum_amplitude_every_distance_gets_its_pulse():
    params = TrackerParams(**{**P.__dict__, "min_accel_amplitude": 0.0})
    assert decide(0.0, 0.0, 0.0, target=(0.2, 0.0), params=params).amplitude == pytest.approx(0.4)


def stream(tracker: Tracker, seconds: float, rate: float = 10.0, desired: float = 2.0):
    """Plans and states every tick, always asking for a steer."""
    pulses, t = [], 0.0
    while t < seconds - 1e-9:
        tracker.update_plan(PlanInput(3, MTC, desired, (1.0, 0.0), received=t))
        pulses += [
            (t, p)
            for p in tracker.step(swarm([(3, 0.0, 0.0, 0.0, True, 0.05, 0.0)], stamp=t), t, t)
        ]
        t = round(t + 1 / rate, 9)
    return pulses


def test_paper_profile_gates_nothing_but_a_running_pulse():
    """A cyborg that needs steering at every plan is stimulated back to back (the paper's
    tracker has no refractory time or duty limit), one pulse train at a time."""
    t = Tracker(P, [3])
    pulses = stream(t, 60.0)
    starts = [ts for ts, _ in pulses]
    assert all(b - a == pytest.approx(0.5) for a, b in itertools.pairwise(starts))
    assert t.autonomy(3, 60.0) < 0.01


def test_hardware_protection_adds_refractory_time():
    pulses = stream(Tracker(PROTECTED, [3]), 3.0)
    starts = [t for t, _ in pulses]
    gaps = [b - a for a, b in itertools.pairwise(starts)]
    assert all(g >= P.pulse_duration + P.refractory - 1e-9 for g in gaps)
    assert gaps[0] == pytest.approx(0.8)  # 0.5 s pulse + 0.3 s refractory, on the 10 Hz grid


def test_hardware_protection_holds_the_duty_limit_under_a_stream_of_plans():
    params = TrackerParams(**{**PROTECTED.__dict__, "refractory": 0.0, "duty_limit": 0.3})
    t = Tracker(params, [3])
    pulses = stream(t, 60.0)
    for start in range(0, 50):
        in_window = sum(p.duration for ts, p in pulses if start <= ts < start + 10)
        assert in_window <= 0.3 * 10 + 1e-9
    assert t.counters[3].stimulated_time == pytest.approx(len(pulses) * 0.5)
    assert t.counters[3].pulses[StimulusKind.LEFT] == len(pulses)
    assert t.autonomy(3, 60.0) == pytest.approx(1 - len(pulses) * 0.5 / 59.9, abs=0.01)


def test_stale_or_untracked_states_and_stale_plans_give_nothing():
    assert decide(2.0, 0.0, 0.05, tracked=False) is None
    t = Tracker(P, [3])
    t.update_plan(PlanInput(3, MTC, 2.0, (1.0, 0.0), received=10.0))
    s = swarm([(3, 0.0, 0.0)], stamp=10.0)
    assert t.step(s, state_received=9.4, now=10.0) == []  # the state message is 0.6 s old
    s.last_valid_pose_time[0] = 9.3  # the pose in it is 0.7 s old
    assert t.step(s, state_received=10.0, now=10.0) == []
    s.last_valid_pose_time[0] = 10.0
    assert t.step(s, state_received=10.6, now=10.6) == []  # the plan is 0.6 s old
    assert t.step(None, state_received=0.0, now=10.6) == []
    assert len(t.step(s, state_received=10.0, now=10.4)) == 1  # all fresh: a pulse


def test_unknown_cyborgs_are_ignored():
    t = Tracker(P, [3])
    t.update_plan(PlanInput(9, MTC, 2.0, (1.0, 0.0), received=0.0))
    assert t.step(swarm([(9, 0.0, 0.0)]), 0.0, 0.0) == []


@settings(max_examples=300, deadline=None)
@given(
    st.floats(0.01, 1e6),
    st.floats(0.01, 1e6),
    st.floats(0, 100),
    st.floats(-4, 4),
)
def test_never_above_2_5_volts_whatever_the_gains(steer, gain, distance, desired):
    params = TrackerParams(**{**P.__dict__, "steer_amplitude": steer, "accel_gain": gain})
    pulse = decide(desired, 0.0, 0.0, target=(distance, 0.0), params=params)
    assert pulse is None or 0 < pulse.amplitude <= 2.5


@pytest.mark.parametrize(
    "change",
    [
        dict(max_amplitude=3.0),
        dict(theta_threshold=0.0),
        dict(duty_limit=0.0),
        dict(hardware_protection=True, pulse_duration=7.0),
        dict(v_threshold=math.nan),
    ],
)
def test_invalid_parameters_are_refused(change):
    with pytest.raises(ValueError):
        TrackerParams(**{**P.__dict__, **change})


def test_a_round_is_decided_at_once_and_a_non_finite_plan_in_it_dropped():
    t = Tracker(P, [1, 2, 3])
    s = swarm(
        [(k, 0.0, float(k), 0.0, True, 0.05, 0.0) for k in (1, 2, 3)], stamp=10.0
    )  # all walking along +x
    plans = [
        PlanInput(1, MTC, math.pi / 2, (1.0, 0.0), 10.0),  # 90 deg to the left: steer
        PlanInput(2, MTC, math.nan, (1.0, 0.0), 10.0),
        PlanInput(3, FREE, 0.0, (1.0, 0.0), 10.0),  # free motion: nothing
    ]
    pulses, dropped = t.decide_round(plans, s, state_received=10.0, now=10.0)
    assert [(p.cyborg_id, p.kind) for p in pulses] == [(1, StimulusKind.LEFT)]
    assert dropped == [2] and 2 not in t.plans


def test_plan_inputs_read_each_row_of_a_round():
    r = round_of(
        [
            Plan(
                4,
                PlanMode.GO_TO_GOAL,
                "leader",
                target_position=(2.0, 1.0),
                desired_velocity=(0.0, -0.1),
                desired_position=(0.0, 0.0),
            ),
            Plan(5, PlanMode.HOLD, "leader"),
        ],
        3.0,
        "world",
    )
    assert plan_inputs(r, received=3.25) == [
        PlanInput(4, GOAL, -math.pi / 2, (2.0, 1.0), 3.25),
        PlanInput(5, HOLD, 0.0, (0.0, 0.0), 3.25),
    ]


def test_a_round_naming_a_cyborg_twice_acts_on_its_newest_plan_once():
    t = Tracker(P, [1])
    s = swarm([(1, 0.0, 0.0, 0.0, True, 0.05, 0.0)], stamp=10.0)
    plans = [
        PlanInput(1, FREE, 0.0, (1.0, 0.0), 10.0),
        PlanInput(1, MTC, -math.pi / 2, (1.0, 0.0), 10.0),  # the newer: 90 deg to the right
    ]
    pulses, _ = t.decide_round(plans, s, state_received=10.0, now=10.0)
    assert [(p.cyborg_id, p.kind) for p in pulses] == [(1, StimulusKind.RIGHT)]  # then busy
