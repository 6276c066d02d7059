"""arena_sim.sensors: the emulated IMU and UWB reproduce the noise they are configured with."""

from __future__ import annotations

import math

import numpy as np
import pytest

from arena_sim.arena import load_arena
from arena_sim.sensors import ImuParams, OnboardSensors, UwbParams
from arena_sim.world import DEFAULTS, build_world, step_world
from cyborg_common.swarm import DEFAULTS as SWARM_DEFAULTS
from cyborg_common.swarm import swarm_from_values

IMU = ImuParams(
    rate=20.0,
    gyro_noise_density=0.001,
    gyro_bias_initial=0.0,
    gyro_bias_walk=0.0,
    speed_scale_error=0.0,
    speed_noise=0.004,
)
UWB = UwbParams(
    rate=2.0, range_limit=2.0, range_noise=0.1, nlos_bias_mean=0.3, drop_probability=0.05
)


@pytest.fixture(scope="module")
def paper():
    return load_arena("paper")


def sensors(arena, n=2, imu=IMU, uwb=UWB, anchors=(), seed=3) -> OnboardSensors:
    return OnboardSensors(n, imu, uwb, np.array(anchors), arena, np.random.default_rng(seed))


def run(s: OnboardSensors, pos: np.ndarray, seconds: float, yaw_rate: float = 0.1):
    """Every sample of ``seconds`` s of the bodies at ``pos`` turning at ``yaw_rate`` rad/s."""
    imus, rounds, dt = [], [], 0.05
    speed = np.full(len(pos), 0.03)
    for k in range(int(seconds / dt)):
        yaw0 = np.full(len(pos), yaw_rate * k * dt)
        i, r = s.sample(k * dt, (k + 1) * dt, yaw0, yaw0 + yaw_rate * dt, pos, speed)
        imus += i
        rounds += r
    return imus, rounds


def test_the_gyro_and_speed_noise_are_as_configured(paper):
    s = sensors(paper)
    imus, _ = run(s, np.array([[1.0, 1.0], [1.5, 1.0]]), 200.0)
    rate_error = np.array([m.yaw_rate for m in imus]) - 0.1
    assert len(imus) == 4000  # 20 Hz
    # discrete white noise of a density: density / sqrt(sample period)
    assert np.std(rate_error) == pytest.approx(0.001 * math.sqrt(20.0), rel=0.05)
    assert abs(np.mean(rate_error)) < 3 * 0.001 * math.sqrt(20.0) / math.sqrt(rate_error.size)
    speed_error = np.array([m.speed for m in imus]) - 0.03
    assert np.std(speed_error) == pytest.approx(0.004, rel=0.05)
    # the integrated yaw drifts as a random walk of the white noise, and says so in its variance
    final = imus[-1]
    assert final.yaw_variance[0] == pytest.approx(0.001**2 * 200.0, rel=0.01)


def test_a_gyro_bias_makes_the_integrated_yaw_drift(paper):
    biased = ImuParams(20.0, 0.0, 0.01, 0.0, 0.0, 0.0)
    s = sensors(paper, imu=biased, seed=5)
    imus, _ = run(s, np.array([[1.0, 1.0], [1.5, 1.0]]), 100.0, yaw_rate=0.0)
    drift = np.array(imus[-1].yaw)
    assert np.allclose(drift, s.bias * 100.0, atol=1e-9)  # no white noise: bias x time exactly
    assert imus[-1].yaw_variance[0] == pytest.approx(0.01**2 * 100.0**2)


def test_ranges_have_their_noise_reach_and_losses(paper):
    # two cyborgs 1 m apart in the open (the paper arena's lower-left corner has no rock)
    pos = np.array([[0.3, 0.3], [1.3, 0.3], [3.3, 0.3]])  # the third is beyond the 2 m reach
    s = sensors(paper, n=3)
    _, rounds = run(s, pos, 2000.0)
    pair = np.concatenate([r.distance[(r.from_id == 0) & (r.to_id == 1)] for r in rounds])
    assert not any(((r.from_id == 0) & (r.to_id == 2)).any() for r in rounds)  # out of reach
    assert len(rounds) == 4000
    assert len(pair) / len(rounds) == pytest.approx(0.95, abs=0.015)  # 5 % dropped
    assert np.mean(pair) == pytest.approx(1.0, abs=0.01)
    assert np.std(pair) == pytest.approx(0.1, rel=0.05)
    assert all(np.all(r.variance == pytest.approx(0.01)) for r in rounds[:10])


def test_a_rock_between_two_cyborgs_makes_their_range_read_long(paper):
    rock = np.array(paper.rocks[0]).mean(axis=0)  # the line through the rock's centre crosses it
    pos = np.array([rock - (0.4, 0.0), rock + np.array([0.4, 0.0])])
    clear = np.array([[0.3, 0.3], [1.1, 0.3]])
    s = sensors(paper, uwb=UwbParams(2.0, 2.0, 0.01, 0.3, 0.0))
    _, blocked = run(s, pos, 500.0)
    _, open_ = run(sensors(paper, uwb=UwbParams(2.0, 2.0, 0.01, 0.3, 0.0)), clear, 500.0)
    excess = np.concatenate([r.distance for r in blocked]) - 0.8
    assert np.mean(excess) == pytest.approx(0.3, rel=0.15)  # exponential, mean nlos_bias_mean
    assert np.mean(np.concatenate([r.distance for r in open_]) - 0.8) == pytest.approx(0, abs=0.003)


def test_anchors_are_ranged_by_index(paper):
    s = sensors(paper, n=1, anchors=[(0.0, 0.0), (0.3, 1.3), (3.5, 3.5)])
    _, rounds = run(s, np.array([[0.3, 0.3]]), 10.0)
    r = rounds[0]
    assert r.to_anchor.all() and set(r.to_id) <= {0, 1}  # the third anchor is beyond reach
    d = dict(zip(r.to_id, r.distance, strict=True))
    assert d[1] == pytest.approx(1.0, abs=0.4)


def test_sensing_never_changes_the_insects_run():
    values = {**SWARM_DEFAULTS.load(), **DEFAULTS.load(), "swarm.size": 5}
    swarm = swarm_from_values(values)
    worlds = [build_world({**values, "sensors.enabled": on}, swarm) for on in (False, True)]
    for _ in range(200):
        steps = [step_world(w, []) for w in worlds]
    assert np.array_equal(worlds[0].engine.pos, worlds[1].engine.pos)
    assert not steps[0].imu and steps[1].imu and steps[1].ranges
