"""The insects' behaviours measured from tracks with known answers (#39)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cyborg_common.contract import Channel, StimulusKind
from cyborg_test_common.arena_factory import engine
from swarm_experiment.execution import run_trial
from swarm_experiment.insect_measures import (
    PulseHistory,
    bootstrap_mean,
    bouts,
    habituation,
    lab_measures,
    meetings,
    pulse_history,
    pulse_responses,
    wall_visits,
)

RATE = 100.0  # Hz, a mocap's


def track(segments, noise: float = 0.001, seed: int = 1):
    """A track from (duration s, speed m/s, turn rate rad/s) segments, starting at the origin
    heading +x, sampled at RATE with ``noise`` m of marker noise."""
    dt = 1 / RATE
    speed = np.concatenate([np.full(round(d * RATE), v) for d, v, _ in segments])
    rate = np.concatenate([np.full(round(d * RATE), w) for d, _, w in segments])
    heading = np.concatenate(([0.0], np.cumsum(rate[:-1] * dt)))
    x = np.concatenate(([0.0], np.cumsum(speed[:-1] * np.cos(heading[:-1]) * dt)))
    y = np.concatenate(([0.0], np.cumsum(speed[:-1] * np.sin(heading[:-1]) * dt)))
    rng = np.random.default_rng(seed)
    times = np.arange(len(x)) * dt
    x, y = x + rng.normal(0, noise, len(x)), y + rng.normal(0, noise, len(y))
    return times, x, y, np.ones(len(x), bool)


def test_a_90_degree_turn_of_radius_15_cm_then_a_20_cm_run_is_measured_as_such():
    v, radius = 0.05, 0.15
    turn_s = radius * (math.pi / 2) / v
    segments = [(2.0, 0.02, 0.0), (0.1, 0.02, 0.0), (turn_s, v, v / radius), (4.0, v, 0.0)]
    segments.append((3.0, 0.0, 0.0))
    times, x, y, tracked = track(segments)
    (r,) = pulse_responses(times, x, y, tracked, [(2.0, int(StimulusKind.LEFT), 2.0)])
    assert r.responded and r.latency == pytest.approx(0.1, abs=0.1)
    assert math.degrees(r.turn_angle) == pytest.approx(90.0, rel=0.1)  # left: positive
    assert r.turn_radius == pytest.approx(radius, rel=0.1)
    assert r.turn_rate == pytest.approx(v / radius, rel=0.15)
    # the forward walking, the turn included: its 23.6 cm arc and the 20 cm run
    assert r.run_distance == pytest.approx(radius * math.pi / 2 + 0.20, rel=0.1)
    assert r.run_speed == pytest.approx(v, rel=0.1)


def test_a_pulse_the_insect_walks_or_rests_through_is_no_response_whatever_the_noise():
    for seed in range(20):
        for speed in (0.0, 0.02):
            times, x, y, tracked = track([(8.0, speed, 0.0)], seed=seed)
            (r,) = pulse_responses(times, x, y, tracked, [(3.0, int(StimulusKind.RIGHT), 1.0)])
            assert not r.responded and math.isnan(r.turn_angle) and math.isnan(r.latency)


def test_a_pulse_without_a_tracked_second_before_it_is_not_measured():
    times, x, y, tracked = track([(8.0, 0.02, 0.0)])
    tracked[(times > 2.0) & (times < 3.0)] = False
    assert pulse_responses(times, x, y, tracked, [(3.0, 0, 1.0)]) == []


def test_bouts_drawn_from_known_exponentials_are_found_with_their_lengths():
    rng = np.random.default_rng(4)
    walks, rests = rng.exponential(20.0, 40), rng.exponential(10.0, 40)
    walks, rests = np.maximum(walks, 1.0), np.maximum(rests, 1.0)  # a bout lasts a second at least
    segments = [
        s for w, r in zip(walks, rests, strict=True) for s in ((w, 0.03, 0.0), (r, 0.0, 0.0))
    ]
    found = bouts(*track(segments))
    walking = [b.duration for b in found if b.walking]
    resting = [b.duration for b in found if not b.walking]
    # every bout but the first (cut by the start) and the last (by the end), each within the
    # 0.5 s the 1 s smoothing and the hysteresis move its ends by (a walk's start is seen early,
    # its end late: walks come out about 0.4 s long, rests as much short)
    assert len(walking) == 39 and len(resting) == 39
    np.testing.assert_allclose(walking, walks[1:], atol=0.5)
    np.testing.assert_allclose(resting, rests[:-1], atol=0.5)
    mean, low, high = bootstrap_mean(walking)
    assert low < np.mean(walks[1:]) < high and mean == pytest.approx(np.mean(walks[1:]), abs=0.5)


def test_a_lost_marker_cuts_a_bout_out_and_no_value_has_no_interval():
    times, x, y, tracked = track([(5.0, 0.03, 0.0), (5.0, 0.0, 0.0)] * 4)
    tracked[(times > 22.0) & (times < 23.0)] = False  # in the third walk
    found = bouts(times, x, y, tracked)
    assert [(round(b.start), b.walking) for b in found] == [
        (5, False),
        (10, True),
        (15, False),
        (25, False),
        (30, True),
    ]
    assert all(math.isnan(v) for v in bootstrap_mean([math.nan]))


@pytest.mark.parametrize(
    ("after_meeting", "outcome"),
    [
        ([(0.2, 0.03, 0.0), (4.0, 0.0, 0.0)], (True, False, False)),  # stops 9 cm short
        ([(1.0, 0.03, math.pi / 2), (3.0, 0.03, 0.0)], (False, True, False)),  # turns away
        # walks on into it, and is held there
        ([(2.3, 0.03, 0.0), (2.0, 0.0, 0.0)], (True, False, True)),
    ],
)
def test_two_insects_meeting_head_on_stop_turn_away_or_touch(after_meeting, outcome):
    """One walks at 3 cm/s toward another resting 40 cm ahead; it meets it (10 cm) at 10 s."""
    times, x, y, tracked = track([(10.0, 0.03, 0.0), *after_meeting])
    times, x, y, tracked = (a[: len(times)] for a in (times, x, y, tracked))
    other = (np.full(len(times), 0.4), np.zeros(len(times)), np.ones(len(times), bool))
    (meeting,) = meetings(times, (x, y, tracked), other)
    assert meeting.time == pytest.approx(10.0, abs=0.05)
    assert (meeting.stopped, meeting.turned_away, meeting.touched) == outcome
    assert meetings(times, other, (x, y, tracked)) == []  # the resting one was not walking


def test_the_simulated_insects_responses_are_measured_as_the_model_makes_them():
    """arena_sim's insect, pulsed on its left antenna at 2 V every 12 s, alike from pulse to
    pulse: the model's table gives a 126 degree turn at 55.6 deg/s within 18.9 cm of forward
    walking (a third of the way from its 1 V to its 4 V row)."""
    e = engine(1, seed=2, name="open_field", scale=3.0, response_individual_sigma=0.0,
               response_jitter=0.0)  # fmt: skip
    e.place(0, 5.0, 5.0, 0.0)
    times, xy, pulses = [], [], []
    while e.t < 180.0:
        if round(e.t / e.dt) % round(12.0 / e.dt) == round(6.0 / e.dt):
            e.apply_stimulus(0, Channel.TURN_LEFT, 2.0, 0.5, 50.0)
            pulses.append((e.t, int(StimulusKind.LEFT), 2.0))
        e.step()
        times.append(e.t)
        xy.append(e.pos[0].copy())
    x, y = np.array(xy).T
    found = pulse_responses(np.array(times), x, y, np.ones(len(x), bool), pulses)
    shown = [r for r in found if r.responded]
    assert len(found) == 15 and len(shown) >= 9  # response_probability 0.85, some habituation
    assert np.median([r.turn_angle for r in shown]) == pytest.approx(math.radians(126), rel=0.15)
    assert np.median([r.turn_rate for r in shown]) == pytest.approx(math.radians(55.6), rel=0.15)
    # the response lasts as long as the table's walk takes, and the sand slows every stride
    sand = e.arena.ground_scales(e.pos[:1])[0][0]
    assert np.median([r.run_distance for r in shown]) == pytest.approx(0.189 * sand, rel=0.1)


def test_a_simulated_runs_insects_are_all_measured():
    """A minute of individual control: every kind of pulse, bouts and meetings are measured, each
    estimate with its interval and the number of events it rests on."""
    m = lab_measures(run_trial("individual", 3, "paper", 60.0, stop_when_arrived=False))
    assert m.responded and all(
        0.0 < e.value <= 1.0 and e.events >= 10 for e in m.responded.values()
    )
    for estimate in (m.latency, m.turn_angle, m.run_distance, m.stopped_at_meeting):
        assert estimate.events > 0 and estimate.low <= estimate.value <= estimate.high


def test_a_pulses_history_counts_its_recent_pulses_and_its_rest():
    onsets = np.array([0.0, 10.0, 50.0, 65.0, 70.0])
    assert pulse_history(onsets, 0.0) == PulseHistory(0, math.inf)  # the first
    assert pulse_history(onsets, 70.0) == PulseHistory(3, 5.0)  # 10 s is 60 s back: counted
    assert pulse_history(onsets, 200.0) == PulseHistory(0, 130.0)


def test_habituation_shares_fall_with_recent_pulses_as_drawn():
    """Pulses turned to with a probability that falls with the recent pulses (0.8, 0.6, 0.4,
    0.2 in the four bins) and does not depend on the rest: each bin's share recovered within
    its interval, the rest table flat."""
    rng = np.random.default_rng(4)
    recent = rng.integers(0, 10, 4000)
    truth = np.select([recent == 0, recent <= 2, recent <= 5], [0.8, 0.6, 0.4], 0.2)
    rest = rng.exponential(40.0, 4000)
    turned = rng.random(4000) < truth
    history = [PulseHistory(int(n), float(r)) for n, r in zip(recent, rest, strict=True)]
    got = habituation(turned.tolist(), history)
    shares = got["recent pulses"]
    assert list(shares) == ["0", "1 to 2", "3 to 5", "6 or more"]
    for (label, e), p in zip(shares.items(), (0.8, 0.6, 0.4, 0.2), strict=True):
        assert e.low <= p <= e.high and abs(e.value - p) < 0.06, label
        assert e.events == int(np.sum(truth == p))
    by_rest = [e.value for e in got["rest since the last pulse"].values()]
    assert len(by_rest) == 4 and np.ptp(by_rest) < 0.08
    assert habituation([], []) == {"recent pulses": {}, "rest since the last pulse": {}}


def wall_at(distance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A wall parallel to the x axis below the track, ``distance`` (k,) m away at each sample
    (a short wall, or none near, where it is far): the distance and its normal, pointing +y."""
    return distance, np.column_stack((np.zeros(len(distance)), np.ones(len(distance))))


def test_a_walk_along_a_wall_is_one_visit_moving_along_it():
    # 30 s at 3 cm/s along x, passing 2 cm from a wall from 10 to 20 s (elsewhere 20 cm)
    times, x, y, tracked = track([(30.0, 0.03, 0.0)])
    near = np.where((times >= 10.0) & (times < 20.0), 0.02, 0.2)
    visits, near_s, walking_s = wall_visits(times, (x, y, tracked), *wall_at(near))
    assert len(visits) == 1
    assert visits[0].time == pytest.approx(10.0, abs=0.02)
    assert visits[0].duration == pytest.approx(10.0, abs=0.05)
    assert visits[0].along == pytest.approx(1.0)
    assert near_s == pytest.approx(10.0, abs=0.05) and walking_s == pytest.approx(30.0, abs=1.0)


def test_a_walk_along_a_wall_at_the_visits_distance_is_one_visit():
    # along a wall 4.5 to 5.5 cm away, wavering across the 5 cm line every second
    times, x, y, tracked = track([(30.0, 0.03, 0.0)])
    wavering = 0.05 + 0.005 * np.sin(2 * np.pi * times)
    near = np.where((times >= 10.0) & (times < 20.0), wavering, 0.2)
    visits, _, _ = wall_visits(times, (x, y, tracked), *wall_at(near))
    assert len(visits) == 1 and visits[0].duration == pytest.approx(10.0, abs=0.3)


def test_walking_straight_at_a_wall_and_back_is_a_visit_across_it():
    # toward a wall along y = 0 (heading -y) into its 5 cm, a half turn in place, and away again
    times, x, y, tracked = track([(8.0, 0.03, 0.0), (1.0, 0.0, math.pi), (8.0, 0.03, 0.0)])
    x, y = y, 0.28 - x  # from 28 cm to 4 cm of it, and back
    visits, _, _ = wall_visits(times, (x, y, tracked), *wall_at(np.abs(y)))
    assert visits and all(v.along < 0.35 for v in visits)


def test_visits_cut_by_the_tracks_end_or_a_lost_marker_are_left_out():
    times, x, y, tracked = track([(30.0, 0.03, 0.0)])
    to_the_end = np.where(times >= 20.0, 0.02, 0.2)  # near the wall until the track ends
    assert wall_visits(times, (x, y, tracked), *wall_at(to_the_end))[0] == []
    middle = np.where((times >= 10.0) & (times < 20.0), 0.02, 0.2)
    lost = tracked & ~((times >= 14.0) & (times < 15.0))
    assert wall_visits(times, (x, y, lost), *wall_at(middle))[0] == []
    unknown = np.full(len(times), np.nan)  # no arena: nothing near anything
    visits, near_s, walking_s = wall_visits(
        times, (x, y, tracked), unknown, np.column_stack((unknown, unknown))
    )
    assert (visits, near_s, walking_s) == ([], 0.0, 0.0)
