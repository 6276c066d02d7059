"""The estimator's rule, pose by pose, compiled: what
:class:`~mocap_bridge.estimator.SwarmEstimator` does with each pose of a block, in arrival order
(frame by frame, each frame's bodies in order).

Written as the rule reads, one pose at a time, and compiled by numba, so that a block of frames
costs what its arithmetic costs (about a microsecond a frame of 20 bodies) instead of a hundred
numpy calls over small arrays. Every operation here is the IEEE one numpy performs on the same
numbers (comparisons, +, -, *, sqrt, hypot, all correctly rounded or libm's), so a pose is judged
and kept to the bit as before. The yaw's arctan2 is left to numpy (``yaw_of``): numpy's is its own
vectorised routine, whose results differ from libm's in the last bit.
"""

from __future__ import annotations

import math
from enum import StrEnum
from typing import NamedTuple

import numba
import numpy as np


class Rejection(StrEnum):
    """Why a pose was dropped."""

    NON_FINITE = "non_finite"  # NaN or infinite position or orientation
    ZERO_POSE = "zero_pose"  # all-zero position: how some Vicon drivers report occlusion
    BAD_QUATERNION = "bad_quaternion"  # zero, or norm off 1 by more than quaternion_tolerance
    OUTSIDE_ARENA = "outside_arena"  # beyond the field (arena_frame.bounds) plus margin
    STAMP_NOT_NEWER = "stamp_not_newer"  # stamp going backwards or repeated
    FUTURE_STAMP = "future_stamp"  # more than max_stamp_lead ahead of the bridge's clock
    WRONG_FRAME = "wrong_frame"  # header frame_id other than the configured frame_id
    JUMP = "jump"  # faster than max_speed since the last valid pose
    UNKNOWN_BODY = "unknown_body"  # not in the swarm definition


REASONS: tuple[Rejection, ...] = tuple(Rejection)
CODE = {reason: code for code, reason in enumerate(REASONS)}  # a pose's code: its reason's index
ACCEPTED = -1  # the code of a kept pose
ABSENT = -2  # the code of a body a frame of a block does not show
# the codes as the compiled rule reads them (numba takes module-level ints as constants)
_NON_FINITE = CODE[Rejection.NON_FINITE]
_ZERO_POSE = CODE[Rejection.ZERO_POSE]
_BAD_QUATERNION = CODE[Rejection.BAD_QUATERNION]
_OUTSIDE_ARENA = CODE[Rejection.OUTSIDE_ARENA]
_STAMP_NOT_NEWER = CODE[Rejection.STAMP_NOT_NEWER]
_FUTURE_STAMP = CODE[Rejection.FUTURE_STAMP]
_WRONG_FRAME = CODE[Rejection.WRONG_FRAME]
_JUMP = CODE[Rejection.JUMP]
_UNKNOWN_BODY = CODE[Rejection.UNKNOWN_BODY]

DONE = 0  # every pose of the block taken
GROW_WINDOWS = 1  # the velocity windows must grow before the pose at (frame, column) is kept
GROW_RING = 2  # the frame-rate ring must grow before it is (then it goes on at the new slots)


class Limits(NamedTuple):
    """The checks' limits (BridgeParams and the field). The compiled rule takes this and the
    other tuples below as plain tuples (``tuple(limits)``: a named one costs microseconds more
    to dispatch) and unpacks them in their fields' order."""

    tracking_timeout: float  # s
    max_speed: float  # m/s
    jump_tolerance: float  # m
    velocity_window: float  # s
    quaternion_tolerance: float
    max_stamp_lead: float  # s
    clock_step_confirmation: float  # s
    x_low: float  # m, the field's bounds widened by the arena margin
    x_high: float  # m
    y_low: float  # m
    y_high: float  # m


class BodyColumns(NamedTuple):
    """Each body's state, one row per body of the swarm (the estimator's arrays, changed in
    place)."""

    last_stamp: np.ndarray  # (n,) s, mocap clock, of each body's last valid pose (-inf: none)
    last_receive: np.ndarray  # (n,) s, bridge clock, when it was received
    position: np.ndarray  # (n, 2) m, the last valid position
    accepted: np.ndarray  # (n,) valid poses kept
    rejected: np.ndarray  # (n, len(REASONS)) poses dropped, by reason
    clock_steps: np.ndarray  # (n,) times re-acquired on a mocap clock that stepped back
    step_since: np.ndarray  # (n,) s, bridge clock: when a run of old rising stamps began (NaN)
    step_stamp: np.ndarray  # (n,) s, mocap clock: that run's last stamp (NaN for none)
    window_t: np.ndarray  # (n, slots) s, the velocity window's stamps (-inf: an empty slot)
    window_x: np.ndarray  # (n, slots) m
    window_y: np.ndarray  # (n, slots) m
    receive_times: np.ndarray  # (n, slots) s, bridge clock, of the last second's valid poses
    ring_next: np.ndarray  # (n,) the slot of receive_times the next one takes (a ring each)
    newest_receive: np.ndarray  # (1,) s, bridge clock, of the newest kept pose
    # the last valid yaw's atan2 arguments, 2(wz + xy) and w^2 + x^2 - y^2 - z^2 (see yaw_of)
    yaw_y: np.ndarray  # (n,)
    yaw_x: np.ndarray  # (n,)


class BlockStates(NamedTuple):
    """The state after each frame of a block (written when ``record``)."""

    stamp: np.ndarray  # (k,) s, bridge clock: the newest kept pose's receive time
    x: np.ndarray  # (k, n) m
    y: np.ndarray  # (k, n) m
    tracked: np.ndarray  # (k, n) bool, at bridge time ``now``
    seen_any: np.ndarray  # (k,) bool
    yaw_y: np.ndarray  # (k, n) each body's heading's atan2 arguments (BodyColumns.yaw_y)
    yaw_x: np.ndarray  # (k, n)


@numba.njit(cache=True, inline="always")
def _argmin(a: np.ndarray, r: int) -> int:
    """The first column of row ``r``'s least value (np.argmin's choice; no NaN in ``a``): the
    least found first, in a loop that vectorises."""
    least = a[r, 0]
    for s in range(1, a.shape[1]):
        least = min(least, a[r, s])
    for s in range(a.shape[1]):
        if a[r, s] == least:
            return s
    return 0


@numba.njit(cache=True, inline="always")
def _pose_code(
    stamp: float,
    receive: float,
    raw_position: np.ndarray,
    raw_orientation: np.ndarray,
    f: int,
    c: int,
    x: float,
    y: float,
    quaternion_tolerance: float,
    max_stamp_lead: float,
    field: tuple[float, float, float, float],
) -> int:
    """The first check of a pose alone it fails (its reason's code), or ACCEPTED, in the order of
    :class:`Rejection`."""
    finite = math.isfinite(stamp)
    for i in range(3):
        finite = finite and math.isfinite(raw_position[f, c, i])
    for i in range(4):
        finite = finite and math.isfinite(raw_orientation[f, c, i])
    if not finite:
        return _NON_FINITE
    if (
        raw_position[f, c, 0] == 0.0
        and raw_position[f, c, 1] == 0.0
        and raw_position[f, c, 2] == 0.0
    ):
        return _ZERO_POSE
    square = 0.0
    for i in range(4):
        square += raw_orientation[f, c, i] * raw_orientation[f, c, i]
    if abs(math.sqrt(square) - 1.0) > quaternion_tolerance:
        return _BAD_QUATERNION
    x_low, x_high, y_low, y_high = field
    if not (x_low <= x <= x_high and y_low <= y <= y_high):
        return _OUTSIDE_ARENA
    if stamp - receive > max_stamp_lead:
        return _FUTURE_STAMP
    return ACCEPTED


@numba.njit(cache=True)
def take_block(
    frame0: int,
    column0: int,
    rows: np.ndarray,
    present: np.ndarray,
    stamps: np.ndarray,
    receive: np.ndarray,
    raw_position: np.ndarray,
    raw_orientation: np.ndarray,
    position: np.ndarray,
    orientation: np.ndarray,
    wrong_frame: bool,
    limits: tuple,
    body: tuple,
    codes: np.ndarray,
    record: bool,
    now: float,
    states: tuple,
) -> tuple[int, int, int]:
    """Take the block's poses from (``frame0``, ``column0``) on, one by one: each checked, its
    code into ``codes`` ((k, b): ACCEPTED, its reason's code, ABSENT), kept when valid, and each
    body's last kept pose (frame * b + column) into ``last_kept``; with ``record``, the state
    after each frame into ``states``. Returns (DONE, k, 0), or (GROW_*, frame, column) of a pose
    to take again once the windows or the ring have grown (nothing of it kept yet; taking it
    again judges it the same)."""
    k, b = present.shape
    (timeout, max_speed, jump_tolerance, velocity_window) = limits[:4]
    (quaternion_tolerance, max_stamp_lead, clock_step_confirmation) = limits[4:7]
    field = limits[7:]
    (last_stamp, last_receive, kept_position, accepted, rejected, clock_steps) = body[:6]
    (step_since, step_stamp, window_t, window_x, window_y, receive_times) = body[6:12]
    (ring_next, newest, yaw_y, yaw_x) = body[12:]
    state_stamp, state_x, state_y, state_tracked, state_seen, state_yaw_y, state_yaw_x = states
    n = accepted.shape[0]
    for f in range(frame0, k):
        stamp, at = stamps[f], receive[f]
        for c in range(column0 if f == frame0 else 0, b):
            if not present[f, c]:
                codes[f, c] = ABSENT
                continue
            r = rows[c]
            if r < 0:
                codes[f, c] = _UNKNOWN_BODY
                continue
            x, y = position[f, c, 0], position[f, c, 1]
            if wrong_frame:
                code = _WRONG_FRAME
            else:
                code = _pose_code(
                    stamp,
                    at,
                    raw_position,
                    raw_orientation,
                    f,
                    c,
                    x,
                    y,
                    quaternion_tolerance,
                    max_stamp_lead,
                    field,
                )
            if code == ACCEPTED:  # the checks against the body's last valid pose
                if stamp <= last_stamp[r]:
                    code = _STAMP_NOT_NEWER
                else:
                    allowed = max_speed * (stamp - last_stamp[r]) + jump_tolerance
                    moved = math.hypot(x - kept_position[r, 0], y - kept_position[r, 1])
                    if at - last_receive[r] <= timeout and accepted[r] > 0 and moved > allowed:
                        code = _JUMP
            if code == _STAMP_NOT_NEWER:
                # a run of rising stamps (a repeated old frame is not one) lasting
                # clock_step_confirmation s: the mocap clock stepped back, and the body is
                # re-acquired on the new clock (its pose kept: every other check had passed, and
                # a re-acquired body's jump is not checked)
                if math.isnan(step_since[r]) or stamp <= step_stamp[r]:
                    step_since[r] = at
                elif at - step_since[r] >= clock_step_confirmation:
                    last_stamp[r] = last_receive[r] = -math.inf
                    clock_steps[r] += 1
                    code = ACCEPTED
                step_stamp[r] = stamp
            codes[f, c] = code
            if code != ACCEPTED:
                rejected[r, code] += 1
                continue
            if at - last_receive[r] > timeout:
                window_t[r, :] = -math.inf  # re-acquired: old samples would fake a velocity
            slot = _argmin(window_t, r)
            if window_t[r, slot] >= stamp - velocity_window:
                return GROW_WINDOWS, f, c
            ring = ring_next[r]
            if receive_times[r, ring] > at - 1.0:  # the ring's oldest: none may be lost
                return GROW_RING, f, c
            window_t[r, slot] = stamp
            window_x[r, slot] = x
            window_y[r, slot] = y
            receive_times[r, ring] = at
            ring_next[r] = (ring + 1) % receive_times.shape[1]
            step_since[r] = step_stamp[r] = math.nan
            kept_position[r, 0] = x
            kept_position[r, 1] = y
            last_stamp[r] = stamp
            last_receive[r] = at
            accepted[r] += 1
            newest[0] = max(newest[0], at)
            qx, qy = orientation[f, c, 0], orientation[f, c, 1]
            qz, qw = orientation[f, c, 2], orientation[f, c, 3]
            yaw_y[r] = 2.0 * (qw * qz + qx * qy)
            yaw_x[r] = qw * qw + qx * qx - qy * qy - qz * qz
        if record:
            seen_any = False
            for r in range(n):
                seen = accepted[r] > 0
                seen_any = seen_any or seen
                state_x[f, r] = kept_position[r, 0]
                state_y[f, r] = kept_position[r, 1]
                state_tracked[f, r] = seen and now - last_receive[r] <= timeout
                state_yaw_y[f, r] = yaw_y[r]
                state_yaw_x[f, r] = yaw_x[r]
            state_stamp[f] = newest[0]
            state_seen[f] = seen_any
    return DONE, k, 0
