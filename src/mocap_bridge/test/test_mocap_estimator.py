"""mocap_bridge's estimator: heading, speed, bad input, tracking loss (pure, no ROS)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from cyborg_common.arena_frame import ArenaFrame
from cyborg_common.mocap_frame import PoseBlock, PoseFrame
from cyborg_common.swarm import SwarmDefinition
from cyborg_test_common.estimator_reference import PerBodyEstimator
from mocap_bridge.estimator import REASONS, BridgeParams, Rejection, SwarmEstimator, yaw_of
from mocap_bridge.kernel import BodyColumns

P = BridgeParams(
    tracking_timeout=0.5,
    max_speed=0.5,
    jump_tolerance=0.02,
    arena_margin=0.1,
    velocity_window=0.5,
    min_direction_speed=0.005,
    quaternion_tolerance=0.05,
    max_stamp_lead=1.0,
    clock_step_confirmation=0.2,
)
SWARM = SwarmDefinition(size=3)
ARENA = ArenaFrame((0.0, 3.5, 0.0, 3.5), (0.0, 0.0, 0.0), 0.0, "z", "arena")


def quat(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def feed(est, body, times, xs, ys, yaws, latency=0.002):
    for t, x, y, yaw in zip(times, xs, ys, yaws, strict=True):
        assert est.add_pose(body, t, t + latency, (x, y, 0.01), quat(yaw)) is None


def test_straight_track_gives_velocity_heading_and_direction():
    est = SwarmEstimator(SWARM, P, ARENA)
    t = np.arange(0, 2, 0.01)
    feed(est, "cyborg01", t, 1.0 + 0.03 * t, 2.0 + 0.01 * t, np.full_like(t, 0.3))
    s = est.snapshot(now=t[-1] + 0.01)
    k = 1
    assert s.tracked[k] and not s.tracked[0]
    assert (s.vx[k], s.vy[k]) == pytest.approx((0.03, 0.01), abs=1e-6)
    assert s.speed[k] == pytest.approx(math.hypot(0.03, 0.01), abs=1e-6)
    assert s.heading[k] == pytest.approx(0.3)
    assert s.moving_direction[k] == pytest.approx(math.atan2(0.01, 0.03), abs=1e-4)
    # stamped on the bridge's clock: when the newest pose was received
    received = t[-1] + 0.002
    assert s.stamp == pytest.approx(received)
    assert s.last_valid_pose_time[k] == pytest.approx(received)
    assert s.x[k] == pytest.approx(1.0 + 0.03 * t[-1])


def test_turning_track_heading_follows_and_velocity_lags_half_a_window():
    est = SwarmEstimator(SWARM, P, ARENA)
    omega, r = 0.5, 0.4  # rad/s, m: 0.2 m/s around (1.75, 1.75)
    t = np.arange(0, 6, 0.01)
    angle = omega * t
    feed(
        est, "cyborg02", t, 1.75 + r * np.cos(angle), 1.75 + r * np.sin(angle), angle + math.pi / 2
    )
    s = est.snapshot(now=t[-1])
    assert s.heading[2] == pytest.approx(math.remainder(angle[-1] + math.pi / 2, 2 * math.pi))
    lagged_direction = angle[-1] + math.pi / 2 - omega * P.velocity_window / 2
    assert math.remainder(s.moving_direction[2] - lagged_direction, 2 * math.pi) == pytest.approx(
        0.0, abs=0.01
    )
    assert s.speed[2] == pytest.approx(omega * r, rel=0.01)


def test_noise_and_jittered_timing_still_give_the_speed():
    rng = np.random.default_rng(1)
    est = SwarmEstimator(SWARM, P, ARENA)
    t = np.cumsum(rng.uniform(0.004, 0.016, size=400))  # 60 to 250 Hz, irregular
    noise = rng.normal(0, 0.001, size=(2, len(t)))  # 1 mm
    feed(est, "cyborg01", t, 1.0 + 0.03 * t + noise[0], 1.0 + noise[1], np.zeros_like(t))
    s = est.snapshot(now=t[-1])
    assert s.vx[1] == pytest.approx(0.03, abs=0.004) and s.vy[1] == pytest.approx(0.0, abs=0.004)


def test_slow_body_moves_in_the_direction_it_faces():
    est = SwarmEstimator(SWARM, P, ARENA)
    t = np.arange(0, 1, 0.01)
    feed(est, "cyborg01", t, np.full_like(t, 1.0), np.full_like(t, 1.0), np.full_like(t, -2.0))
    s = est.snapshot(now=1.0)
    assert s.speed[1] == pytest.approx(0.0, abs=1e-9) and s.moving_direction[1] == pytest.approx(
        -2.0
    )


@pytest.mark.parametrize(
    "position, orientation, reason",
    [
        ((math.nan, 1.0, 0.0), quat(0), Rejection.NON_FINITE),
        ((1.0, math.inf, 0.0), quat(0), Rejection.NON_FINITE),
        ((1.0, 1.0, 0.0), (0.0, 0.0, math.nan, 1.0), Rejection.NON_FINITE),
        ((0.0, 0.0, 0.0), quat(0), Rejection.ZERO_POSE),
        ((1.0, 1.0, 0.0), (0.0, 0.0, 0.0, 0.0), Rejection.BAD_QUATERNION),
        ((1.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.2), Rejection.BAD_QUATERNION),
        ((3.7, 1.0, 0.0), quat(0), Rejection.OUTSIDE_ARENA),
        ((1.0, -0.2, 0.0), quat(0), Rejection.OUTSIDE_ARENA),
        ((1.3, 1.0, 0.0), quat(0), Rejection.JUMP),  # 0.3 m in 0.1 s: 3 m/s
    ],
)
def test_bad_poses_are_dropped_counted_and_do_not_move_the_body(position, orientation, reason):
    est = SwarmEstimator(SWARM, P, ARENA)
    assert est.add_pose("cyborg01", 1.0, 1.0, (1.0, 1.0, 0.0), quat(0.5)) is None
    assert est.add_pose("cyborg01", 1.1, 1.1, position, orientation) is reason
    assert est.stats("cyborg01").rejected[reason] == 1 and est.stats("cyborg01").accepted == 1
    s = est.snapshot(now=1.1)
    assert (s.x[1], s.y[1], s.heading[1]) == (1.0, 1.0, pytest.approx(0.5))


def test_stamps_going_backwards_or_repeating_are_dropped():
    est = SwarmEstimator(SWARM, P, ARENA)
    est.add_pose("cyborg01", 2.0, 2.0, (1.0, 1.0, 0.0), quat(0))
    assert (
        est.add_pose("cyborg01", 1.9, 2.01, (1.0, 1.0, 0.0), quat(0)) is Rejection.STAMP_NOT_NEWER
    )
    assert (
        est.add_pose("cyborg01", 2.0, 2.02, (1.0, 1.0, 0.0), quat(0)) is Rejection.STAMP_NOT_NEWER
    )
    assert est.stats("cyborg01").rejected[Rejection.STAMP_NOT_NEWER] == 2


def walk(est, body, stamps, receive_offset):
    """Poses of a body walking at 0.05 m/s along x, stamped ``stamps``, received
    ``receive_offset`` s later on the bridge's clock; the reasons of those dropped."""
    reasons = []
    for stamp in stamps:
        t = stamp + receive_offset
        reasons.append(est.add_pose(body, stamp, t, (1.0 + 0.05 * (t % 10), 1.0, 0.0), quat(0)))
    return reasons


def test_a_far_future_stamp_is_rejected_and_never_becomes_the_reference():
    est = SwarmEstimator(SWARM, P, ARENA)
    assert set(walk(est, "cyborg01", np.arange(10.0, 11.0, 0.01), 0.0)) == {None}
    stamp_before = est.snapshot(now=11.0).stamp
    day = 86400.0
    # 0.2 s of poses stamped a day ahead (received at 11.0 .. 11.2 on the bridge's clock)
    future = walk(est, "cyborg01", np.arange(11.0, 11.2, 0.01) + day, -day)
    assert set(future) == {Rejection.FUTURE_STAMP}
    assert est.stats("cyborg01").rejected[Rejection.FUTURE_STAMP] == len(future)
    assert est.snapshot(now=11.2).stamp == stamp_before  # a rejected pose never stamps the state
    # the right clock again: accepted at once, the body tracked, the state on the bridge's clock
    accepted = np.arange(11.2, 11.5, 0.01)
    assert set(walk(est, "cyborg01", accepted, 0.0)) == {None}
    s = est.snapshot(now=11.5)
    assert s.tracked[1] and s.stamp == pytest.approx(accepted[-1])
    assert s.stamp - s.last_valid_pose_time[1] < 0.01


def test_a_backward_step_of_the_mocap_clock_reacquires_the_body_after_confirmation():
    est = SwarmEstimator(SWARM, P, ARENA)
    walk(est, "cyborg01", np.arange(100.0, 101.0, 0.01), 0.0)
    # the mocap PC restarts: its stamps are now 30 s behind the bridge's clock
    after = walk(est, "cyborg01", np.arange(71.0, 72.0, 0.01), 30.0)
    refused = after.index(None)
    assert set(after[:refused]) == {Rejection.STAMP_NOT_NEWER}
    # re-acquired once the run of rising old stamps has lasted clock_step_confirmation (0.2 s)
    assert refused == pytest.approx(P.clock_step_confirmation / 0.01, abs=1)
    assert set(after[refused:]) == {None}
    s = est.snapshot(now=102.0)
    # stamped on the bridge's clock, which went on rising
    assert s.tracked[1] and s.stamp == pytest.approx(71.0 + 0.01 * (len(after) - 1) + 30.0)
    assert s.vx[1] == pytest.approx(0.05, abs=1e-6)  # the window restarted on the new clock


def test_a_repeated_old_frame_is_not_a_clock_step():
    est = SwarmEstimator(SWARM, P, ARENA)
    walk(est, "cyborg01", np.arange(10.0, 11.0, 0.01), 0.0)
    # the same stale frame (stamp 10.5) delivered again and again for a second
    for k in range(100):
        t = 11.0 + 0.01 * k
        assert (
            est.add_pose("cyborg01", 10.5, t, (1.2, 1.0, 0.0), quat(0)) is Rejection.STAMP_NOT_NEWER
        )
    assert est.snapshot(now=11.0).x[1] == pytest.approx(1.0 + 0.05 * (10.99 % 10))


def test_a_pose_in_another_frame_is_rejected():
    est = SwarmEstimator(SWARM, P, ARENA, frame_id="world")
    assert est.add_pose("cyborg01", 1.0, 1.0, (1.0, 1.0, 0.0), quat(0), "world") is None
    assert (
        est.add_pose("cyborg01", 1.1, 1.1, (2.0, 2.0, 0.0), quat(0), "camera")
        is Rejection.WRONG_FRAME
    )
    frame = PoseFrame(1.2, 1, ("cyborg01",), np.array([[2.0, 2.0, 0.0]]), np.array([quat(0)]))
    assert est.add_frame(frame, 1.2, "map") == [("cyborg01", Rejection.WRONG_FRAME)]
    assert est.snapshot(now=1.2).x[1] == 1.0


def test_a_body_never_seen_is_published_without_nan():
    est = SwarmEstimator(SWARM, P, ARENA)
    walk(est, "cyborg01", np.arange(1.0, 1.5, 0.01), 0.0)
    s = est.snapshot(now=1.5)
    columns = (s.last_valid_pose_time, s.x, s.y, s.heading, s.vx, s.vy, s.speed)
    assert all(np.isfinite(c).all() for c in columns)
    assert not s.tracked[0] and (s.x[0], s.y[0], s.last_valid_pose_time[0]) == (0.0, 0.0, 0.0)
    assert (s.role == [0, 1, 1]).all()


def test_unknown_bodies_are_counted():
    est = SwarmEstimator(SWARM, P, ARENA)
    assert est.add_pose("cyborg77", 1.0, 1.0, (1.0, 1.0, 0.0), quat(0)) is Rejection.UNKNOWN_BODY
    assert est.unknown["cyborg77"] == 1


def test_a_frame_takes_each_body_as_its_pose_would_and_names_what_it_dropped():
    est = SwarmEstimator(SWARM, P, ARENA)
    frame = PoseFrame(
        1.0,
        100,
        ("cyborg00", "cyborg77", "cyborg02"),
        np.array([[1.0, 1.0, 0.0], [2.0, 2.0, 0.0], [math.nan, 1.0, 0.0]]),
        np.array([quat(0.3), quat(0.0), quat(0.0)]),
    )
    assert est.add_frame(frame, 1.002) == [
        ("cyborg77", Rejection.UNKNOWN_BODY),
        ("cyborg02", Rejection.NON_FINITE),
    ]
    s = est.snapshot(now=1.002)
    assert s.tracked.tolist() == [True, False, False] and s.heading[0] == pytest.approx(0.3)
    assert est.stats("cyborg00").last_stamp == 1.0 and est.unknown["cyborg77"] == 1


def test_a_slightly_non_unit_quaternion_is_accepted_with_its_yaw():
    assert yaw_of(*(2 * c for c in quat(1.2))) == pytest.approx(1.2)
    est = SwarmEstimator(SWARM, P, ARENA)
    assert (
        est.add_pose("cyborg01", 1.0, 1.0, (1.0, 1.0, 0.0), tuple(1.03 * c for c in quat(-2.5)))
        is None
    )
    assert est.snapshot(1.0).heading[1] == pytest.approx(-2.5)


def test_loss_keeps_the_last_pose_and_reacquisition_restores_tracking():
    est = SwarmEstimator(SWARM, P, ARENA)
    t = np.arange(0, 1, 0.01)
    feed(est, "cyborg00", t, 1.0 + 0.03 * t, np.full_like(t, 1.0), np.zeros_like(t))
    last_t = t[-1]
    assert est.snapshot(now=last_t + 0.49).tracked[0]
    lost = est.snapshot(now=last_t + 0.51)
    assert not lost.tracked[0]
    assert lost.x[0] == pytest.approx(1.0 + 0.03 * last_t) and lost.last_valid_pose_time[
        0
    ] == pytest.approx(last_t + 0.002)  # received 2 ms after its stamp
    assert lost.vx[0] == 0.0  # no velocity is claimed for a body that is not seen
    # re-acquired 6 s later, 0.5 m away (allowed: it was unseen), and the velocity restarts
    t2 = last_t + 6 + np.arange(0, 0.2, 0.01)
    feed(est, "cyborg00", t2, 1.5 + 0.01 * (t2 - t2[0]), np.full_like(t2, 1.0), np.zeros_like(t2))
    back = est.snapshot(now=t2[-1])
    assert back.tracked[0] and back.x[0] == pytest.approx(1.5 + 0.01 * (t2[-1] - t2[0]))
    assert back.vx[0] == pytest.approx(0.01, abs=1e-6)


def test_a_run_of_jumps_ends_one_timeout_later():
    est = SwarmEstimator(SWARM, P, ARENA)
    est.add_pose("cyborg01", 0.0, 0.0, (1.0, 1.0, 0.0), quat(0))
    t = np.arange(0.01, 1.0, 0.01)
    results = [est.add_pose("cyborg01", ti, ti, (2.0, 2.0, 0.0), quat(0)) for ti in t]
    first_ok = next(k for k, r in enumerate(results) if r is None)
    assert all(r is Rejection.JUMP for r in results[:first_ok])
    assert t[first_ok] == pytest.approx(P.tracking_timeout, abs=0.011)
    assert est.snapshot(now=t[-1]).x[1] == 2.0


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="arena_margin"):
        BridgeParams(**{**P.__dict__, "arena_margin": -0.1})
    with pytest.raises(ValueError, match="tracking_timeout"):
        BridgeParams(**{**P.__dict__, "tracking_timeout": 0.0})


@pytest.mark.parametrize("dx, ok", [(0.069, True), (0.071, False)])
def test_jump_allowance_is_max_speed_times_dt_plus_tolerance(dx, ok):
    est = SwarmEstimator(SWARM, P, ARENA)
    est.add_pose("cyborg01", 1.0, 1.0, (1.0, 1.0, 0.0), quat(0))
    result = est.add_pose(
        "cyborg01", 1.1, 1.1, (1.0 + dx, 1.0, 0.0), quat(0)
    )  # allowed 0.5 * 0.1 + 0.02 m
    assert (result is None) == ok


def test_window_regression_matches_least_squares_over_a_long_wall_clock_run():
    """The window's fit gives numpy's least-squares slope to 1e-9 m/s after 12 000 samples with
    wall-clock stamps (1.8e9 s) and jittered frame times at about 170 Hz (the window grows past
    its first 64 slots), then again after a re-acquisition."""
    rng = np.random.default_rng(4)
    est = SwarmEstimator(SWARM, P, ARENA)
    t, kept = 1.8e9, []
    for k in range(12_000):
        t += 0.006 + rng.uniform(-0.001, 0.001) + (0.6 if k == 8_000 else 0.0)  # lost 0.6 s
        x, y = 2.0 + 0.03 * math.sin(k / 300) + rng.normal(0, 0.001), 1.0 + 1e-6 * k
        assert est.add_pose("cyborg01", t, t, (x, y, 0.0), quat(0)) is None
        kept = [s for s in kept if s[0] >= t - P.velocity_window] if k != 8_000 else []
        kept.append((t, x, y))
        if k % 997 == 0 or k == 11_999:
            data = np.array(kept)
            v = est.snapshot(now=t)
            if len(data) >= 3:
                slope = [np.polyfit(data[:, 0] - data[0, 0], data[:, c], 1)[0] for c in (1, 2)]
                assert (v.vx[1], v.vy[1]) == pytest.approx(slope, abs=1e-9)
    assert len(data) > 64 and data[-1, 0] - data[0, 0] <= P.velocity_window


def faulty_stream(seed: int, frames: int = 1500, period: float = 0.01, faults: float = 1.0):
    """Frames about ``period`` s apart (100 Hz) of every body and a stranger (cyborg77), with
    what a mocap feed does wrong (``faults`` times as often): markers lost for a while, NaN and
    zero poses, bad quaternions, poses outside the arena, jumps, stale and repeated stamps, stamps
    from the future, a clock stepping back, another frame_id, a body named twice in a frame, and
    a pause of the whole feed for longer than the tracking timeout: (frame, receive s,
    frame_id)."""
    rng = np.random.default_rng(seed)
    bodies = [*SWARM.bodies, "cyborg77"]
    clock_offset, t = 0.0, 100.0
    for k in range(frames):
        t += period * (1 + rng.uniform(-0.3, 0.3)) + (0.6 if k % 500 == 250 else 0.0)
        if k == frames // 2:
            clock_offset = -30.0  # the mocap PC restarted
        shown = [b for b in bodies if rng.random() > (0.6 if 400 < k < 500 else 0.03)]
        if rng.random() < 0.02 * faults and shown:
            shown.append(shown[0])
        n = len(shown)
        phase = t * 0.3 + np.arange(n)
        position = np.column_stack(
            (1.5 + np.cos(phase), 1.5 + np.sin(phase), np.full(n, 0.01))
        ) + rng.normal(0, 0.001, (n, 3))
        yaw = phase + math.pi / 2
        orientation = np.column_stack((np.zeros(n), np.zeros(n), np.sin(yaw / 2), np.cos(yaw / 2)))
        for i in range(n):
            fault = rng.random() / faults
            if fault < 0.01:
                position[i, rng.integers(3)] = rng.choice([math.nan, math.inf])
            elif fault < 0.02:
                position[i] = 0.0
            elif fault < 0.03:
                orientation[i] *= 1.2
            elif fault < 0.04:
                position[i, 0] = 5.0
            elif fault < 0.05:
                position[i, :2] += 0.4
        stamp = t + clock_offset
        if rng.random() < 0.02 * faults:
            stamp -= 0.05  # a late frame
        elif rng.random() < 0.005 * faults:
            stamp += 86400.0  # a day ahead
        frame_id = "map" if rng.random() < 0.01 * faults else None
        yield PoseFrame(stamp, k, tuple(shown), position, orientation), t + 0.002, frame_id


def assert_same_state(a, b) -> None:
    for name in ("tracked", "role", "id"):
        assert (getattr(a, name) == getattr(b, name)).all(), name
    for name in ("x", "y", "heading", "last_valid_pose_time", "vx", "vy", "speed"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-9)
    assert a.stamp == b.stamp
    turned = np.angle(np.exp(1j * (a.moving_direction - b.moving_direction)))
    np.testing.assert_allclose(turned, 0.0, atol=1e-6)


@pytest.mark.parametrize("seed", [1, 2])
def test_a_frame_at_once_gives_what_the_per_body_estimator_gave(seed):
    """Frame by frame, the vectorised estimator drops the same poses for the same reasons and
    publishes the same state as the per-body one (cyborg_test_common.estimator_reference),
    through a feed with every fault the checks know, a clock step and marker loss."""
    fast, reference = SwarmEstimator(SWARM, P, ARENA), PerBodyEstimator(SWARM, P, ARENA)
    reasons = Counter()
    for frame, receive, frame_id in faulty_stream(seed):
        dropped = fast.add_frame(frame, receive, frame_id)
        assert dropped == reference.add_frame(frame, receive, frame_id)
        reasons.update(reason for _body, reason in dropped)
        if fast.seen_any:
            assert_same_state(fast.snapshot(receive + 0.001), reference.snapshot(receive + 0.001))
        rates = [fast.frame_rate(body, receive + 0.5) for body in SWARM.bodies]
        assert rates == [reference.frame_rate(body, receive + 0.5) for body in SWARM.bodies]
    for body in SWARM.bodies:
        stats, track = fast.stats(body), reference.tracks[body]
        assert (stats.accepted, stats.clock_steps) == (track.accepted, track.clock_steps)
        assert stats.rejected == {r: track.rejected[r] for r in Rejection}
    assert fast.unknown == reference.unknown
    assert set(reasons) == set(Rejection)  # the stream exercised every check
    assert fast.clock_steps.sum() > 0


def test_poses_one_by_one_give_what_the_per_body_estimator_gave():
    fast, reference = SwarmEstimator(SWARM, P, ARENA), PerBodyEstimator(SWARM, P, ARENA)
    for frame, receive, frame_id in faulty_stream(7, frames=800):
        for body, position, orientation in zip(
            frame.body_names, frame.position, frame.orientation, strict=True
        ):
            args = (body, frame.stamp, receive, tuple(position), tuple(orientation), frame_id)
            assert fast.add_pose(*args) is reference.add_pose(*args)
        if fast.seen_any:
            assert_same_state(fast.snapshot(receive), reference.snapshot(receive))


def test_the_frame_rate_counts_the_last_second_of_valid_poses_at_any_rate():
    est = SwarmEstimator(SWARM, P, ARENA)
    for k in range(1, 1001):  # 2 s at 500 Hz: more poses a second than a window first holds
        est.add_pose("cyborg01", k / 500, k / 500, (1.0 + k * 1e-4, 1.0, 0.0), (0, 0, 0, 1))
    assert est.frame_rate("cyborg01", 2.0) == 500.0
    assert est.frame_rate("cyborg01", 2.5) == 250.0  # half a second since the last pose
    assert est.frame_rate("cyborg01", 3.0) == 0.0
    assert est.frame_rate("cyborg02", 2.0) == 0.0  # never seen


def test_poses_are_placed_in_the_arena_frame_before_they_are_checked():
    # OptiTrack-style: y up; the field's corner at (5, 0, 2) in the mocap's coordinates, the
    # arena's x axis a quarter turn from the mocap's
    placed = ArenaFrame((0.0, 3.5, 0.0, 3.5), (5.0, 0.0, 2.0), math.pi / 2, "y", "arena")
    est = SwarmEstimator(SWARM, P, placed)
    facing_mocap_x = (0.0, 0.0, 0.0, 1.0)
    # 1 m from the corner along the arena's x: the mocap's -z after levelling, turned by 90 deg
    assert est.add_pose("cyborg01", 1.0, 1.0, (5.0, 0.02, 1.0), facing_mocap_x) is None
    s = est.snapshot(1.0)
    assert (s.x[1], s.y[1], s.heading[1]) == pytest.approx((1.0, 0.0, -math.pi / 2))
    # inside the mocap's own bounds, outside the field once placed
    assert est.add_pose("cyborg02", 1.0, 1.0, (1.0, 0.0, 1.0), facing_mocap_x) is (
        Rejection.OUTSIDE_ARENA
    )


def assert_identical(a: SwarmEstimator, b: SwarmEstimator) -> None:
    for name, x, y in zip(BodyColumns._fields, a._body, b._body, strict=True):
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True), name
    assert np.array_equal(a.heading, b.heading) and a.unknown == b.unknown


def blocks_of(stream, rng):
    """The stream's frames in blocks of one to six over every body (present or not), one
    frame_id each; a frame naming a body twice as a block of its own."""
    bodies = (*SWARM.bodies, "cyborg77")
    pending: list = []

    def block():
        frames = [frame for frame, _, _ in pending]
        return PoseBlock.of_frames(frames, bodies), [r for _, r, _ in pending], pending[0][2]

    for item in stream:
        frame, _, frame_id = item
        twice = len(set(frame.body_names)) < len(frame.body_names)
        if pending and (twice or frame_id != pending[0][2] or len(pending) >= rng.integers(1, 7)):
            yield block(), pending
            pending = []
        if twice:
            yield (PoseBlock.of(frame), [item[1]], frame_id), [item]
        else:
            pending.append(item)
    if pending:
        yield block(), pending


@pytest.mark.parametrize(
    ("seed", "period", "faults"), [(1, 0.01, 1.0), (2, 0.01, 0.1), (3, 0.0025, 0.1)]
)
def test_a_block_of_frames_gives_what_its_frames_one_by_one_give_to_the_bit(seed, period, faults):
    """Frames taken a block at a time (as the headless graph takes a simulated step's) drop the
    same poses and leave the estimator exactly as frame by frame, through every fault, a clock
    step, marker loss, a feed that pauses and windows that grow (400 Hz); the states published
    after each frame of a block are the snapshots one by one would publish, but their velocities."""
    one, many = SwarmEstimator(SWARM, P, ARENA), SwarmEstimator(SWARM, P, ARENA)
    rng = np.random.default_rng(seed)
    sizes = Counter()
    for (block, receives, frame_id), frames in blocks_of(
        faulty_stream(seed, 1500, period, faults), rng
    ):
        now = receives[-1] + 0.001
        expected = []
        for frame, receive, _ in frames:
            expected.append(one.add_frame(frame, receive, frame_id))
            s = one.snapshot(now)
            expected[-1] = (expected[-1], s.stamp, s.x, s.y, s.tracked, one.seen_any)
        codes, states = many.add_block(block, receives, frame_id, now=now)
        sizes[len(block)] += 1
        for f, (dropped, stamp, x, y, tracked, seen_any) in enumerate(expected):
            names = block.body_names
            assert dropped == [
                (names[c], REASONS[code]) for c, code in enumerate(codes[f]) if code >= 0
            ]
            assert bool(states.seen_any[f]) == seen_any
            if seen_any:
                assert states.stamp[f] == stamp
                assert np.array_equal(states.x[f], x) and np.array_equal(states.y[f], y)
                assert np.array_equal(states.tracked[f], tracked)
        assert_identical(one, many)
        a, b = one.snapshot(now), many.snapshot(now)
        for name in ("vx", "vy", "speed", "moving_direction"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert sizes[1] and sum(sizes.values()) < 1000  # blocks of one and of several
    assert one.clock_steps.sum() > 0 and one._body.window_t.shape[1] >= 64
    if period < 0.005:
        assert one._body.window_t.shape[1] > 64  # the windows grew
