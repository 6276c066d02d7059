"""The per-body mocap estimator the bridge ran until commit 07cbfa7 (a deque and running sums per
body, each pose checked on its own), kept as the oracle that
src/mocap_bridge/test/test_mocap_estimator.py holds the vectorised
:class:`mocap_bridge.estimator.SwarmEstimator` to: same input, same output."""

from __future__ import annotations

import math
from collections import Counter, deque
from collections.abc import Sequence

import numpy as np

from cyborg_common.arena_frame import ArenaFrame
from cyborg_common.mocap_frame import PoseFrame
from cyborg_common.swarm import SwarmDefinition
from cyborg_common.swarm_state import SwarmArrays
from mocap_bridge.estimator import BridgeParams, Rejection, yaw_of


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


class PerBodyEstimator:
    """Every body of the swarm, one pose at a time; poses in, SwarmArrays out."""

    def __init__(
        self,
        swarm: SwarmDefinition,
        params: BridgeParams,
        arena: ArenaFrame,
        frame_id: str = "world",
    ):
        self.swarm = swarm
        self.params = params
        self.bounds = (
            arena.bounds
        )  # the frame itself is the mocap's (the oracle predates placement)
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
            frame.body_names, frame.position.tolist(), frame.orientation.tolist(), strict=True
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
        x0, x1, y0, y1 = self.bounds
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
