"""From motion-capture poses to the swarm state, without rclpy.

Per rigid body, each pose is checked (see :class:`Rejection`) and, when valid, kept for
``velocity_window`` seconds. The estimate at any instant:

- position: the last valid pose (mocap noise is around a millimetre; smoothing would only add lag);
- heading: yaw of the last valid quaternion, atan2(2(wz + xy), 1 - 2(y^2 + z^2));
- velocity: the slope of a least-squares line through the positions of the window, against their
  stamps. A regression copes with irregular frame timing (no division by a single frame's dt)
  and averages noise: with 1 mm noise at 100 Hz and a 0.5 s window the velocity noise is about
  1 mm/s, against 140 mm/s for a frame-to-frame difference. It lags by about half the window
  (0.25 s), small beside the insects' walking time scale of seconds;
- moving direction: atan2(vy, vx) when the speed is above ``min_direction_speed``, else the heading.

Time: pose stamps (the mocap's clock) order a body's poses and time its velocity; everything
published is on the bridge's clock. A body is tracked while its last valid pose was received at
most ``tracking_timeout`` ago; the state's stamp is the receive time of the newest accepted pose
and ``last_valid_pose_time`` each body's, so a fault of the mocap clock never reaches the
planners or the tracker. Time faults of the mocap clock:

- a stamp more than ``max_stamp_lead`` ahead of the bridge's clock is rejected (``future_stamp``)
  and never becomes the body's reference;
- a stamp not newer than the body's last is rejected (``stamp_not_newer``), unless it belongs to a
  run of such poses with rising stamps lasting ``clock_step_confirmation`` s: the mocap clock
  stepped back (its PC restarted, say), and the body is re-acquired on the new clock.

An untracked body keeps its last known pose and the time it was last seen. A body that comes back
is re-acquired without the jump check (it may have moved while unseen), so a run of rejected jumps
also ends, at the latest, one timeout later. A body never seen is published at (0, 0) with
``tracked`` false and ``last_valid_pose_time`` 0: no NaN reaches a message.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from cyborg_common.config import Defaults
from cyborg_common.mocap_frame import PoseFrame
from cyborg_common.parameter import (
    NON_NEGATIVE,
    POSITIVE,
    POSITIVE_OR_INFINITE,
    Check,
    check_fields,
    from_values,
    in_range,
    param,
)
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import SwarmArrays

DEFAULTS = Defaults("mocap_bridge.yaml", "mocap_bridge")


class Rejection(str, Enum):
    """Why a pose was dropped."""

    NON_FINITE = "non_finite"  # NaN or infinite position or orientation
    ZERO_POSE = "zero_pose"  # all-zero position: how some Vicon drivers report occlusion
    BAD_QUATERNION = "bad_quaternion"  # zero, or norm off 1 by more than quaternion_tolerance
    OUTSIDE_ARENA = "outside_arena"  # beyond the arena bounds plus margin
    STAMP_NOT_NEWER = "stamp_not_newer"  # stamp going backwards or repeated
    FUTURE_STAMP = "future_stamp"  # more than max_stamp_lead ahead of the bridge's clock
    WRONG_FRAME = "wrong_frame"  # header frame_id other than the configured frame_id
    JUMP = "jump"  # faster than max_speed since the last valid pose
    UNKNOWN_BODY = "unknown_body"  # not in the swarm definition


BOUNDS = Check(
    lambda v: len(v) == 4 and all(map(math.isfinite, v)) and v[0] < v[1] and v[2] < v[3],
    "finite [x_min, x_max, y_min, y_max] with x_min < x_max and y_min < y_max",
)


@dataclass(frozen=True)
class BridgeParams:
    """The bridge's checks and estimation windows."""

    tracking_timeout: float = param(
        "s without a valid pose after which a body is untracked", POSITIVE
    )
    max_speed: float = param("m/s; a pose implying a faster jump is dropped", POSITIVE)
    jump_tolerance: float = param(
        "m allowed beyond max_speed * dt, for marker noise between close frames", NON_NEGATIVE
    )
    arena_bounds: tuple[float, float, float, float] = param(
        "m, [x_min, x_max, y_min, y_max] of the arena", BOUNDS
    )
    arena_margin: float = param("m tolerated outside arena_bounds", NON_NEGATIVE)
    velocity_window: float = param("s of poses the velocity regression uses", POSITIVE)
    min_direction_speed: float = param(
        "m/s below which the moving direction is the heading", NON_NEGATIVE
    )
    quaternion_tolerance: float = param(
        "accepted |norm - 1| of an orientation", in_range(0, 1, False, False)
    )
    max_stamp_lead: float = param(
        "s a pose stamp may be ahead of the bridge's clock (.inf for an unsynchronised mocap "
        "clock)",
        POSITIVE_OR_INFINITE,
    )
    clock_step_confirmation: float = param(
        "s of poses with rising stamps older than a body's last after which the mocap clock is "
        "taken to have stepped back and the body is re-acquired",
        POSITIVE,
    )

    def __post_init__(self) -> None:
        check_fields(self)


def yaw_of(qx: float, qy: float, qz: float, qw: float) -> float:
    """Yaw (rad, in (-pi, pi]) of a quaternion. Both atan2 arguments scale with the squared norm,
    so a slightly non-unit quaternion gives the same yaw.
    """
    return math.atan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)


class BodyTrack:
    """Valid poses of one body within the velocity window, and its counters.

    The velocity regression keeps running sums over the window's samples, so a snapshot costs
    O(1) per body: times and positions relative to a reference sample, and the sums recomputed
    exactly from the window whenever as many samples have left it as it holds, so rounding
    never accumulates (amortised O(1))."""

    def __init__(self) -> None:
        self.samples: deque[tuple[float, float, float]] = deque()  # (stamp s, x m, y m)
        self.heading = 0.0
        self.last_stamp = -math.inf  # s, pose time of the last valid pose
        self.last_receive = -math.inf  # s, bridge time it was received
        self.step_run: tuple[float, float] | None = None  # (first receive s, last stamp s)
        self.clock_steps = 0  # times re-acquired on a mocap clock that stepped back
        self.accepted = 0
        self.rejected: Counter[Rejection] = Counter()
        self.receive_times: deque[float] = deque()  # for the frame rate
        self._ref = (0.0, 0.0, 0.0)  # (s, m, m) the sums are relative to
        self._sums = [0.0] * 6  # sum of t, t^2, x, y, t x, t y (relative)
        self._removed = 0  # samples that left the window since the sums were exact

    def position(self) -> tuple[float, float]:
        """m, the last valid position (the caller checks there is one)."""
        return self.samples[-1][1:]

    def add(self, stamp: float, x: float, y: float, window: float) -> None:
        """Keep a valid sample (s, m, m) and drop those older than ``window`` s before it."""
        if not self.samples:
            self._ref = (stamp, x, y)
        self.samples.append((stamp, x, y))
        self._accumulate(stamp, x, y, 1.0)
        while self.samples[0][0] < stamp - window:
            self._accumulate(*self.samples.popleft(), -1.0)
            self._removed += 1
        if self._removed >= len(self.samples):
            self._recompute()

    def clear(self) -> None:
        """Forget the window (a re-acquired body: old samples would fake a velocity)."""
        self.samples.clear()
        self._recompute()

    def _accumulate(self, stamp: float, x: float, y: float, sign: float) -> None:
        t, dx, dy = stamp - self._ref[0], x - self._ref[1], y - self._ref[2]
        s = self._sums
        s[0] += sign * t
        s[1] += sign * t * t
        s[2] += sign * dx
        s[3] += sign * dy
        s[4] += sign * t * dx
        s[5] += sign * t * dy

    def _recompute(self) -> None:
        self._sums = [0.0] * 6
        self._removed = 0
        if self.samples:
            self._ref = self.samples[0]
            for sample in self.samples:
                self._accumulate(*sample, 1.0)

    def velocity(self) -> tuple[float, float]:
        """m/s, the least-squares slope of the window's positions (0 with fewer than 3)."""
        n = len(self.samples)
        if n < 3:
            return (0.0, 0.0)
        st, stt, sx, sy, stx, sty = self._sums
        denom = n * stt - st * st
        if denom <= 1e-12 * max(n * stt, 1e-300):
            return (0.0, 0.0)
        return ((n * stx - st * sx) / denom, (n * sty - st * sy) / denom)


class SwarmEstimator:
    """Every body of the swarm; poses in, SwarmArrays out."""

    def __init__(self, swarm: SwarmDefinition, params: BridgeParams, frame_id: str = "world"):
        self.swarm = swarm
        self.params = params
        self.frame_id = frame_id
        self.tracks = {name: BodyTrack() for name in swarm.bodies}
        self.unknown: Counter[str] = Counter()
        self.newest_receive = 0.0  # s, bridge time of the newest accepted pose

    def add_pose(
        self,
        body: str,
        stamp: float,
        receive_time: float,
        position: Sequence[float],
        orientation: Sequence[float],
        frame_id: str | None = None,
    ) -> Rejection | None:
        """Check one pose (stamp s on the mocap's clock, received at ``receive_time`` s on the
        bridge's; position x, y, z in m; quaternion x, y, z, w; ``frame_id`` of its header, None
        when handed over in memory) and keep it when valid; returns why it was dropped, or None."""
        track = self.tracks.get(body)
        if track is None:
            self.unknown[body] += 1
            return Rejection.UNKNOWN_BODY
        reason = self._check(track, stamp, receive_time, position, orientation, frame_id)
        if reason is Rejection.STAMP_NOT_NEWER and self._clock_stepped_back(
            track, stamp, receive_time
        ):
            track.last_stamp, track.last_receive = -math.inf, -math.inf  # re-acquired below
            track.clock_steps += 1
            reason = self._check(track, stamp, receive_time, position, orientation, frame_id)
        if reason is not None:
            track.rejected[reason] += 1
            return reason
        track.step_run = None
        x, y = position[0], position[1]
        if receive_time - track.last_receive > self.params.tracking_timeout:
            track.clear()  # re-acquired: old samples would fake a velocity
        track.add(stamp, x, y, self.params.velocity_window)
        track.heading = yaw_of(*orientation)
        track.last_stamp, track.last_receive = stamp, receive_time
        track.accepted += 1
        track.receive_times.append(receive_time)
        while track.receive_times and track.receive_times[0] < receive_time - 1.0:
            track.receive_times.popleft()
        self.newest_receive = max(self.newest_receive, receive_time)
        return None

    def _clock_stepped_back(self, track: BodyTrack, stamp: float, receive_time: float) -> bool:
        """Whether this not-newer stamp confirms a backward step of the mocap clock: it extends
        a run of rising stamps (a repeated old frame does not) that has lasted
        ``clock_step_confirmation`` s."""
        run = track.step_run
        if run is None or stamp <= run[1]:
            track.step_run = (receive_time, stamp)
            return False
        track.step_run = (run[0], stamp)
        return receive_time - run[0] >= self.params.clock_step_confirmation

    def add_frame(
        self, frame: PoseFrame, receive_time: float, frame_id: str | None = None
    ) -> list[tuple[str, Rejection]]:
        """Every body of one multi-body frame, as :meth:`add_pose` takes them one by one; the
        (body, reason) of each dropped pose."""
        rejected = []
        for body, position, orientation in zip(
            frame.body_names, frame.position.tolist(), frame.orientation.tolist()
        ):
            reason = self.add_pose(body, frame.stamp, receive_time, position, orientation, frame_id)
            if reason is not None:
                rejected.append((body, reason))
        return rejected

    def _check(
        self,
        track: BodyTrack,
        stamp: float,
        receive_time: float,
        position: Sequence[float],
        orientation: Sequence[float],
        frame_id: str | None,
    ) -> Rejection | None:
        p = self.params
        if frame_id is not None and frame_id != self.frame_id:
            return Rejection.WRONG_FRAME
        if not all(map(math.isfinite, (stamp, *position, *orientation))):
            return Rejection.NON_FINITE
        if position[0] == 0.0 and position[1] == 0.0 and position[2] == 0.0:
            return Rejection.ZERO_POSE
        if abs(math.sqrt(sum(c * c for c in orientation)) - 1.0) > p.quaternion_tolerance:
            return Rejection.BAD_QUATERNION
        x0, x1, y0, y1 = p.arena_bounds
        m = p.arena_margin
        if not (x0 - m <= position[0] <= x1 + m and y0 - m <= position[1] <= y1 + m):
            return Rejection.OUTSIDE_ARENA
        if stamp - receive_time > p.max_stamp_lead:
            return Rejection.FUTURE_STAMP
        if stamp <= track.last_stamp:
            return Rejection.STAMP_NOT_NEWER
        tracked = receive_time - track.last_receive <= p.tracking_timeout
        if tracked and track.samples:
            lx, ly = track.position()
            allowed = p.max_speed * (stamp - track.last_stamp) + p.jump_tolerance
            if math.hypot(position[0] - lx, position[1] - ly) > allowed:
                return Rejection.JUMP
        return None

    def is_tracked(self, body: str, now: float) -> bool:
        """Whether a valid pose of ``body`` arrived within the tracking timeout of ``now``."""
        return now - self.tracks[body].last_receive <= self.params.tracking_timeout

    def frame_rate(self, body: str, now: float) -> float:
        """Valid poses per second over the last second (Hz)."""
        return float(sum(1 for t in self.tracks[body].receive_times if t > now - 1.0))

    @property
    def seen_any(self) -> bool:
        """Whether any body has a valid pose: before that there is no state to speak of."""
        return any(t.samples for t in self.tracks.values())

    def snapshot(self, now: float) -> SwarmArrays:
        """The swarm state at bridge time ``now``, stamped with the bridge time of the newest
        accepted pose."""
        n = self.swarm.size
        s = SwarmArrays.empty(n, stamp=self.newest_receive, frame_id=self.frame_id)
        for k, body in enumerate(self.swarm.bodies):
            track = self.tracks[body]
            s.id[k] = k
            s.role[k] = int(self.swarm.role(k))
            seen = bool(track.samples)
            s.tracked[k] = seen and self.is_tracked(body, now)
            if seen:
                s.last_valid_pose_time[k] = track.last_receive
                s.x[k], s.y[k] = track.position()
            s.heading[k] = track.heading
            if s.tracked[k]:
                s.vx[k], s.vy[k] = track.velocity()
        s.speed[:] = np.hypot(s.vx, s.vy)
        s.moving_direction[:] = np.where(
            s.speed > self.params.min_direction_speed, np.arctan2(s.vy, s.vx), s.heading
        )
        return s


def estimator_from_values(values: dict, swarm: SwarmDefinition) -> SwarmEstimator:
    """The estimator from the node's parameter values; ValueError names a bad one."""
    params = from_values(BridgeParams, {**values, "arena_bounds": tuple(values["arena_bounds"])})
    return SwarmEstimator(swarm, params, values["frame_id"])
