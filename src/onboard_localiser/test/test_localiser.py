"""onboard_localiser.localiser: converges on synthetic tracks with known noise, within its own
covariance; rejects non-line-of-sight outliers; reports a lost estimate as untracked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cyborg_common.sensing import ImuReading, UwbRound
from cyborg_common.swarm import SwarmDefinition
from onboard_localiser.localiser import LocaliserParams, OnboardLocaliser

ANCHORS = (0.0, 0.0, 3.5, 0.0, 3.5, 3.5, 0.0, 3.5)
PARAMS = LocaliserParams(
    gyro_bias_prior=0.01,
    gyro_bias_walk=1e-4,
    position_process_noise=0.005,
    gate=3.0,
    max_position_sigma=0.25,
    lost_position_sigma=1.0,
)
SIGMA_RANGE, SIGMA_RATE, SIGMA_SPEED = 0.1, 0.005, 0.003  # the synthetic sensors' noise


def localiser(n: int, anchors=ANCHORS) -> OnboardLocaliser:
    return OnboardLocaliser(SwarmDefinition(n, uwb_anchors=anchors), PARAMS)


def anchor_round(t, pos, rng, sigma=SIGMA_RANGE, anchors=ANCHORS) -> UwbRound:
    a = np.array(anchors).reshape(-1, 2)
    ids = np.repeat(np.arange(len(pos)), len(a))
    to = np.tile(np.arange(len(a)), len(pos))
    d = np.linalg.norm(pos[ids] - a[to], axis=1) + rng.normal(0, sigma, len(ids))
    return UwbRound(t, ids, to, np.ones(len(ids), bool), d, np.full(len(ids), sigma**2))


def circle(t: float, k: int) -> tuple[np.ndarray, float, float, float]:
    """Cyborg k walks a circle of 0.5 m at 3 cm/s: position, heading, yaw rate, speed."""
    w = 0.03 / 0.5
    c = np.array([1.0 + 1.5 * (k % 2), 1.0 + 1.5 * (k // 2)])
    phase = w * t + k
    return c + 0.5 * np.array([math.cos(phase), math.sin(phase)]), phase + math.pi / 2, w, 0.03


def test_converges_on_synthetic_tracks_within_its_own_covariance():
    rng, n, bias = np.random.default_rng(7), 4, np.array([0.008, -0.006, 0.004, -0.009])
    loc = localiser(n)
    inside, steps, errors = 0, 0, []
    for k in range(20 * 300):  # 300 s at the IMU's 20 Hz, ranging at 2 Hz
        t = k / 20
        truth = [circle(t, i) for i in range(n)]
        speed = np.array([v + rng.normal(0, SIGMA_SPEED) for *_, v in truth])
        loc.add_speeds(np.arange(n), speed, np.full(n, SIGMA_SPEED**2))
        for i, (_, heading, w, _) in enumerate(truth):
            rate = w + bias[i] + rng.normal(0, SIGMA_RATE)
            loc.add_imu(i, ImuReading(t, rate, heading, 1e-4, SIGMA_RATE**2))
        if k % 10 == 0:
            loc.add_ranges(anchor_round(t, np.array([p for p, *_ in truth]), rng))
        if t < 30 or not loc.fixed.all():
            continue  # after the filter has settled
        for i, (p, *_) in enumerate(truth):
            e = loc.s[i, :2] - p
            d2 = float(e @ np.linalg.solve(loc.P[i, :2, :2], e))
            inside += d2 <= 5.99  # within its 95 % ellipse
            steps += 1
            errors.append(math.hypot(*e))
    assert steps > 0.9 * n * 20 * 270
    assert inside >= 0.9 * steps, inside / steps
    assert np.mean(errors) < 0.06 and loc.tracked().all()
    assert np.allclose(loc.s[:, 3], bias, atol=0.003)  # the gyro biases are learnt


def test_a_range_through_a_rock_is_rejected_and_counted():
    rng, loc = np.random.default_rng(1), localiser(1)
    p = np.array([[1.0, 2.0]])
    for k in range(20):
        loc.add_imu(0, ImuReading(k * 0.5, 0.0, 0.0, 1e-4, 1e-6))
        loc.add_ranges(anchor_round(k * 0.5, p, rng))
    before, rejected = loc.s[0, :2].copy(), loc.counters.ranges_rejected
    exact = anchor_round(10.0, p, rng, sigma=1e-6)
    through_rock = exact.distance[:1] + 0.8  # a non-line-of-sight path reads long
    one = (exact.from_id[:1], exact.to_id[:1], exact.to_anchor[:1])
    loc.add_ranges(UwbRound(10.0, *one, through_rock, np.full(1, 0.01)))
    assert loc.counters.ranges_rejected == rejected + 1
    assert np.allclose(loc.s[0, :2], before)


def test_a_fix_needs_three_references_and_a_lost_estimate_is_untracked():
    rng, loc = np.random.default_rng(2), localiser(1, anchors=ANCHORS[:4])  # two anchors
    p = np.array([[1.0, 1.0]])
    loc.add_imu(0, ImuReading(0.0, 0.0, 0.3, 1e-4, 1e-6))
    loc.add_ranges(anchor_round(0.0, p, rng, anchors=ANCHORS[:4]))
    assert not loc.fixed[0] and not loc.tracked()[0]
    state = loc.state(0.0)
    assert (state.x[0], state.y[0], state.last_valid_pose_time[0]) == (0.0, 0.0, 0.0)

    loc = localiser(1)
    loc.add_imu(0, ImuReading(0.0, 0.0, 0.3, 1e-4, 1e-6))
    loc.add_ranges(anchor_round(0.0, p, rng))
    assert loc.fixed[0] and loc.tracked()[0] and np.allclose(loc.s[0, :2], p[0], atol=0.2)
    assert loc.s[0, 2] == pytest.approx(0.3)  # the heading from the IMU's yaw
    # walking on with no range for a long time: too uncertain to act on, then dropped
    loc.add_speeds(np.array([0]), np.array([0.03]), np.array([0.01**2]))
    untracked_at = None
    for k in range(1, 20 * 600):
        loc.add_imu(0, ImuReading(k / 20, 0.0, 0.3, 1e-4, 1e-6))
        if untracked_at is None and not loc.tracked()[0]:
            untracked_at = k / 20
        if not loc.fixed[0]:
            break
    assert untracked_at is not None and not loc.fixed[0] and loc.counters.lost == 1
    assert not loc.state(k / 20).tracked[0]
    loc.add_ranges(anchor_round(k / 20, p, rng))  # heard the anchors again: fixed anew
    assert loc.fixed[0] and loc.counters.fixes == 2


def test_neighbours_are_relative_positions_with_their_covariance():
    rng, loc = np.random.default_rng(4), localiser(3)
    pos = np.array([[1.0, 1.0], [1.4, 1.0], [3.0, 3.0]])
    for i in range(3):
        loc.add_imu(i, ImuReading(0.0, 0.0, 0.0, 1e-4, 1e-6))
    loc.add_ranges(anchor_round(0.0, pos, rng, sigma=0.01))
    ids, rel, cov = loc.neighbours(0, within=1.0)
    assert list(ids) == [1]
    assert rel[0] == pytest.approx([0.4, 0.0], abs=0.05)
    assert np.allclose(cov[0], loc.P[0, :2, :2] + loc.P[1, :2, :2])


def test_ranges_between_cyborgs_localise_one_without_anchors_in_reach():
    """A cyborg that hears no anchor is fixed from three localised neighbours."""
    rng, loc = np.random.default_rng(6), localiser(4)
    pos = np.array([[1.0, 1.0], [2.0, 1.0], [1.5, 2.0], [1.5, 1.4]])
    for i in range(4):
        loc.add_imu(i, ImuReading(0.0, 0.0, 0.0, 1e-4, 1e-6))
    anchors = anchor_round(0.0, pos[:3], rng, sigma=0.01)
    loc.add_ranges(anchors)
    assert loc.fixed[:3].all() and not loc.fixed[3]
    to = np.arange(3)
    d = np.linalg.norm(pos[to] - pos[3], axis=1) + rng.normal(0, 0.01, 3)
    loc.add_ranges(UwbRound(0.5, np.full(3, 3), to, np.zeros(3, bool), d, np.full(3, 1e-4)))
    assert loc.fixed[3] and np.allclose(loc.s[3, :2], pos[3], atol=0.05)


def test_a_coarse_fix_is_taken_untracked_and_narrowed_by_the_rounds_after_it():
    rng, loc = np.random.default_rng(8), localiser(1)
    p = np.array([[1.2, 2.1]])
    loc.add_imu(0, ImuReading(0.0, 0.0, 0.0, 1e-4, 1e-6))
    loc.add_ranges(anchor_round(0.0, p, rng, sigma=0.5))  # one round: sigma above 0.25 m
    assert loc.fixed[0] and not loc.tracked()[0]
    for k in range(1, 60):
        loc.add_imu(0, ImuReading(k * 0.5, 0.0, 0.0, 1e-4, 1e-6))
        loc.add_ranges(anchor_round(k * 0.5, p, rng, sigma=0.5))
    assert loc.tracked()[0] and np.allclose(loc.s[0, :2], p[0], atol=0.15)


def test_a_fix_leaves_out_the_range_that_read_long_and_refuses_one_it_cannot_check():
    rng, p = np.random.default_rng(9), np.array([[0.95, 1.2]])
    four = anchor_round(0.0, p, rng, sigma=0.01)
    four.distance[2] += 1.0  # the path to the far anchor passed through a rock
    loc = localiser(1)
    loc.add_imu(0, ImuReading(0.0, 0.0, 0.0, 1e-4, 1e-6))
    loc.add_ranges(
        UwbRound(0.0, four.from_id, four.to_id, four.to_anchor, four.distance, np.full(4, 0.01**2))
    )
    assert loc.fixed[0] and np.allclose(loc.s[0, :2], p[0], atol=0.03)
    # with three anchors the same outlier leaves nothing to check it against: no fix
    loc = localiser(1, anchors=ANCHORS[:6])
    three = UwbRound(
        0.0,
        four.from_id[:3],
        four.to_id[:3],
        four.to_anchor[:3],
        four.distance[:3],
        np.full(3, 0.01**2),
    )
    loc.add_ranges(three)
    assert not loc.fixed[0]


def test_an_estimate_most_ranges_disagree_with_is_dropped_and_fixed_anew():
    rng, loc, p = np.random.default_rng(10), localiser(1), np.array([[1.0, 1.0]])
    loc.add_imu(0, ImuReading(0.0, 0.0, 0.0, 1e-4, 1e-6))
    loc.add_ranges(anchor_round(0.0, p, rng))
    loc.s[0, :2] = (2.5, 2.5)  # a wrong estimate, still confident
    loc.add_ranges(anchor_round(0.5, p, rng))
    assert not loc.fixed[0] and loc.counters.inconsistent == 1
    loc.add_ranges(anchor_round(1.0, p, rng))
    assert loc.fixed[0] and np.allclose(loc.s[0, :2], p[0], atol=0.2)


def test_ranges_it_cannot_use_do_not_count_against_an_estimate():
    rng, loc, p = np.random.default_rng(11), localiser(1), np.array([[1.0, 1.0]])
    loc.add_imu(0, ImuReading(0.0, 0.0, 0.0, 1e-4, 1e-6))
    loc.add_ranges(anchor_round(0.0, p, rng))
    loc.s[0, :2] = (0.0, 0.0)  # on anchor 0: a range to it gives no direction to update in
    to_itself = UwbRound(
        0.5, np.zeros(2, int), np.zeros(2, int), np.ones(2, bool), np.zeros(2), np.full(2, 0.01)
    )
    loc.add_ranges(to_itself)
    assert loc.fixed[0] and loc.counters.inconsistent == 0 and loc.counters.ranges_unusable == 2
