"""From motion-capture poses to the swarm state, without rclpy.

Poses are mapped into the arena frame first (:class:`cyborg_common.arena_frame.ArenaFrame`: the
arena's placement in the mocap's coordinates), so everything downstream is in arena coordinates.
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
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

import numpy as np

from cyborg_common.arena_frame import ArenaFrame
from cyborg_common.config import Defaults
from cyborg_common.mocap_frame import PoseFrame
from cyborg_common.parameter import (
    NON_NEGATIVE,
    POSITIVE,
    POSITIVE_OR_INFINITE,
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
    OUTSIDE_ARENA = "outside_arena"  # beyond the field (arena_frame.bounds) plus margin
    STAMP_NOT_NEWER = "stamp_not_newer"  # stamp going backwards or repeated
    FUTURE_STAMP = "future_stamp"  # more than max_stamp_lead ahead of the bridge's clock
    WRONG_FRAME = "wrong_frame"  # header frame_id other than the configured frame_id
    JUMP = "jump"  # faster than max_speed since the last valid pose
    UNKNOWN_BODY = "unknown_body"  # not in the swarm definition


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
    arena_margin: float = param("m tolerated outside the field (arena_frame.bounds)", NON_NEGATIVE)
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


def yaw_of(qx, qy, qz, qw):
    """Yaw (rad, in (-pi, pi]) of quaternions (floats or arrays). Both atan2 arguments scale with
    the squared norm, so a slightly non-unit quaternion gives the same yaw.
    """
    return np.arctan2(2.0 * (qw * qz + qx * qy), qw * qw + qx * qx - qy * qy - qz * qz)


REASONS = tuple(Rejection)
_ACCEPTED = -1  # the code of a kept pose; a dropped one's is its index in REASONS
_CODE = {reason: code for code, reason in enumerate(REASONS)}
_INITIAL_WINDOW = 64  # samples a body's window holds before it grows (0.5 s at 100 Hz is 50)
_NAME_LISTS_KEPT = 256  # lists of body names whose rows are kept (a frame's, see _rows_of)


class BodyStats(NamedTuple):
    """One body's counters, as the diagnostics report them."""

    accepted: int  # valid poses kept
    rejected: dict[Rejection, int]  # poses dropped, by reason
    clock_steps: int  # times re-acquired on a mocap clock that stepped back
    last_stamp: float  # s, mocap clock, of the last valid pose (-inf before one)
    last_receive: float  # s, bridge clock, when it was received (-inf before one)


class SwarmEstimator:
    """Every body of the swarm as one row of arrays (row k: the swarm's body k); poses in, one
    frame's bodies at once, SwarmArrays out.

    A body's velocity window is its row of the sample arrays: the stamps (s) and positions (m)
    of its valid poses, an empty slot's stamp -inf. A new sample takes the row's oldest slot;
    when that one is still inside the window every row grows, so no sample of a window is
    lost however high the frame rate. A snapshot fits every tracked row's line at once, each
    relative to its newest sample (wall-clock stamps of 1.8e9 s keep their precision)."""

    def __init__(
        self,
        swarm: SwarmDefinition,
        params: BridgeParams,
        arena: ArenaFrame,
        frame_id: str = "world",
    ):
        self.swarm = swarm
        self.params = params
        self.arena = arena
        self.frame_id = frame_id
        n = swarm.size
        self._row = {name: k for k, name in enumerate(swarm.bodies)}
        self._role = np.array([int(swarm.role(k)) for k in range(n)], dtype=np.uint8)
        self.last_stamp = np.full(n, -math.inf)  # s, mocap clock, of each body's last valid pose
        self.last_receive = np.full(n, -math.inf)  # s, bridge clock, when it was received
        self.position = np.zeros((n, 2))  # m, the last valid position
        self.heading = np.zeros(n)  # rad, the last valid yaw
        self.accepted = np.zeros(n, dtype=np.int64)
        self.rejected = np.zeros((n, len(REASONS)), dtype=np.int64)  # column: REASONS' index
        self.clock_steps = np.zeros(n, dtype=np.int64)
        # a run of rising stamps older than the body's last: when it began (bridge s) and its
        # last stamp (mocap s); NaN for none
        self._step_since = np.full(n, math.nan)
        self._step_stamp = np.full(n, math.nan)
        self._window_t = np.full((n, _INITIAL_WINDOW), -math.inf)  # s
        self._window_x = np.zeros((n, _INITIAL_WINDOW))  # m
        self._window_y = np.zeros((n, _INITIAL_WINDOW))  # m
        # s, bridge clock: each body's receive times of valid poses, its oldest overwritten first
        # once more than a second old (the frame rate's window)
        self._receive_times = np.full((n, _INITIAL_WINDOW), -math.inf)
        self._frame_rows: dict[tuple[str, ...], tuple[np.ndarray, list[np.ndarray]]] = {}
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
        row = self._row.get(body)
        if row is None:
            self.unknown[body] += 1
            return Rejection.UNKNOWN_BODY
        code = self._add(
            np.array([row]),
            np.array([stamp], dtype=np.float64),
            receive_time,
            np.array([position], dtype=np.float64),
            np.array([orientation], dtype=np.float64),
            frame_id,
        )[0]
        return None if code == _ACCEPTED else REASONS[code]

    def add_frame(
        self, frame: PoseFrame, receive_time: float, frame_id: str | None = None
    ) -> list[tuple[str, Rejection]]:
        """Every body of one multi-body frame, checked and kept together as :meth:`add_pose`
        would take them one by one; the (body, reason) of each dropped pose, in frame order."""
        rows, groups = self._rows_of(frame.body_names)
        codes = np.full(len(rows), _CODE[Rejection.UNKNOWN_BODY])
        for body in np.asarray(frame.body_names, dtype=object)[rows < 0]:
            self.unknown[body] += 1
        for group in groups:
            codes[group] = self._add(
                rows[group],
                np.full(len(group), frame.stamp, dtype=np.float64),
                receive_time,
                frame.position[group],
                frame.orientation[group],
                frame_id,
            )
        return [
            (body, REASONS[code])
            for body, code in zip(frame.body_names, codes.tolist())
            if code != _ACCEPTED
        ]

    def _rows_of(self, names: tuple[str, ...]) -> tuple[np.ndarray, list[np.ndarray]]:
        """Each named body's row (-1 for one the swarm does not define) and the groups of frame
        positions taken together: all known ones, or one by one when a body is named twice (its
        poses one after another, as they would arrive). Kept per list of names, since a mocap
        system names the same bodies frame after frame."""
        known = self._frame_rows.get(names)
        if known is not None:
            return known
        rows = np.array([self._row.get(b, -1) for b in names], dtype=np.intp)
        take = np.flatnonzero(rows >= 0)
        if len(np.unique(rows[take])) == len(take):
            groups = [take] if len(take) else []
        else:
            groups = [take[k : k + 1] for k in range(len(take))]
        if len(self._frame_rows) >= _NAME_LISTS_KEPT:  # bodies flickering in and out of view
            self._frame_rows.clear()
        self._frame_rows[names] = rows, groups
        return rows, groups

    def _add(
        self,
        rows: np.ndarray,
        stamp: np.ndarray,
        receive_time: float,
        position: np.ndarray,
        orientation: np.ndarray,
        frame_id: str | None,
    ) -> np.ndarray:
        """Check poses of distinct bodies (``rows``; (k,) s, (k, 3) m, (k, 4)) and keep the valid
        ones; each pose's code: _ACCEPTED or its rejection's index."""
        p = self.params
        code = np.full(len(rows), _ACCEPTED)

        def drop(mask: np.ndarray, reason: Rejection) -> None:
            code[(code == _ACCEPTED) & mask] = _CODE[reason]  # the first failed check names it

        if frame_id is not None and frame_id != self.frame_id:
            code[:] = _CODE[Rejection.WRONG_FRAME]
        with np.errstate(all="ignore"):  # NaN and inf are dropped here, not warned about
            drop(
                ~(
                    np.isfinite(stamp)
                    & np.isfinite(position).all(axis=1)
                    & np.isfinite(orientation).all(axis=1)
                ),
                Rejection.NON_FINITE,
            )
            drop((position == 0.0).all(axis=1), Rejection.ZERO_POSE)
            norm = np.sqrt(np.sum(orientation * orientation, axis=1))
            drop(np.abs(norm - 1.0) > p.quaternion_tolerance, Rejection.BAD_QUATERNION)
            # where mocap enters: into the arena frame, once
            position, orientation = self.arena.from_mocap(position, orientation)
            x, y = position[:, 0], position[:, 1]
            drop(~self.arena.contains(x, y, p.arena_margin), Rejection.OUTSIDE_ARENA)
            drop(stamp - receive_time > p.max_stamp_lead, Rejection.FUTURE_STAMP)
            drop(stamp <= self.last_stamp[rows], Rejection.STAMP_NOT_NEWER)
            tracked = receive_time - self.last_receive[rows] <= p.tracking_timeout
            allowed = p.max_speed * (stamp - self.last_stamp[rows]) + p.jump_tolerance
            moved = np.hypot(x - self.position[rows, 0], y - self.position[rows, 1])
            drop(tracked & (self.accepted[rows] > 0) & (moved > allowed), Rejection.JUMP)
        self._confirm_clock_steps(rows, stamp, receive_time, code)
        dropped = code != _ACCEPTED
        np.add.at(self.rejected, (rows[dropped], code[dropped]), 1)
        self._keep(
            rows[~dropped], stamp[~dropped], receive_time, position[~dropped], orientation[~dropped]
        )
        return code

    def _confirm_clock_steps(
        self, rows: np.ndarray, stamp: np.ndarray, receive_time: float, code: np.ndarray
    ) -> None:
        """A not-newer stamp that extends a run of rising stamps (a repeated old frame does not)
        lasting ``clock_step_confirmation`` s: the mocap clock stepped back, and the body is
        re-acquired on the new clock (its pose kept)."""
        old = np.flatnonzero(code == _CODE[Rejection.STAMP_NOT_NEWER])
        if len(old) == 0:
            return
        r, t = rows[old], stamp[old]
        starts = np.isnan(self._step_since[r]) | (t <= self._step_stamp[r])
        self._step_since[r[starts]] = receive_time
        self._step_stamp[r] = t
        stepped = ~starts & (
            receive_time - self._step_since[r] >= self.params.clock_step_confirmation
        )
        r = r[stepped]
        self.last_stamp[r] = self.last_receive[r] = -math.inf
        self.clock_steps[r] += 1
        code[old[stepped]] = _ACCEPTED  # every other check had passed, and no jump is checked

    def _keep(
        self,
        rows: np.ndarray,
        stamp: np.ndarray,
        receive_time: float,
        position: np.ndarray,
        orientation: np.ndarray,
    ) -> None:
        if len(rows) == 0:
            return
        p = self.params
        self._step_since[rows] = self._step_stamp[rows] = math.nan
        # re-acquired: old samples would fake a velocity
        self._window_t[
            rows[receive_time - self.last_receive[rows] > p.tracking_timeout]
        ] = -math.inf
        slot = np.argmin(self._window_t[rows], axis=1)  # an empty slot, or the oldest sample
        if (self._window_t[rows, slot] >= stamp - p.velocity_window).any():
            self._grow_windows()
            slot = np.argmin(self._window_t[rows], axis=1)
        self._window_t[rows, slot] = stamp
        self._window_x[rows, slot] = position[:, 0]
        self._window_y[rows, slot] = position[:, 1]
        self.position[rows] = position[:, :2]
        self.heading[rows] = yaw_of(*orientation.T)
        self.last_stamp[rows] = stamp
        self.last_receive[rows] = receive_time
        self.accepted[rows] += 1
        slot = np.argmin(self._receive_times[rows], axis=1)
        if (self._receive_times[rows, slot] > receive_time - 1.0).any():
            n, size = self._receive_times.shape
            self._receive_times = np.hstack((self._receive_times, np.full((n, size), -math.inf)))
            slot = np.argmin(self._receive_times[rows], axis=1)
        self._receive_times[rows, slot] = receive_time
        self.newest_receive = max(self.newest_receive, receive_time)

    def _grow_windows(self) -> None:
        n, size = self._window_t.shape
        self._window_t = np.hstack((self._window_t, np.full((n, size), -math.inf)))
        self._window_x = np.hstack((self._window_x, np.zeros((n, size))))
        self._window_y = np.hstack((self._window_y, np.zeros((n, size))))

    def stats(self, body: str) -> BodyStats | None:
        """A body's counters; None for a body the swarm does not define."""
        row = self._row.get(body)
        if row is None:
            return None
        return BodyStats(
            int(self.accepted[row]),
            {reason: int(c) for reason, c in zip(REASONS, self.rejected[row])},
            int(self.clock_steps[row]),
            float(self.last_stamp[row]),
            float(self.last_receive[row]),
        )

    def is_tracked(self, body: str, now: float) -> bool:
        """Whether a valid pose of ``body`` arrived within the tracking timeout of ``now``."""
        return bool(now - self.last_receive[self._row[body]] <= self.params.tracking_timeout)

    def frame_rate(self, body: str, now: float) -> float:
        """Valid poses per second over the last second (Hz)."""
        return float(np.count_nonzero(self._receive_times[self._row[body]] > now - 1.0))

    @property
    def seen_any(self) -> bool:
        """Whether any body has a valid pose: before that there is no state to speak of."""
        return bool(self.accepted.any())

    def velocity(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """m/s, each row's least-squares slope of its window's positions against their stamps
        (0 with fewer than 3 samples)."""
        newest = self.last_stamp[rows][:, None]
        inside = self._window_t[rows] >= newest - self.params.velocity_window
        count = inside.sum(axis=1)
        t = np.where(inside, self._window_t[rows] - newest, 0.0)
        x = np.where(inside, self._window_x[rows] - self.position[rows, :1], 0.0)
        y = np.where(inside, self._window_y[rows] - self.position[rows, 1:], 0.0)
        st, stt = t.sum(axis=1), (t * t).sum(axis=1)
        denom = count * stt - st * st
        fit = (count >= 3) & (denom > 1e-12 * np.maximum(count * stt, 1e-300))
        denom = np.where(fit, denom, 1.0)
        vx = np.where(fit, (count * (t * x).sum(axis=1) - st * x.sum(axis=1)) / denom, 0.0)
        vy = np.where(fit, (count * (t * y).sum(axis=1) - st * y.sum(axis=1)) / denom, 0.0)
        return vx, vy

    def snapshot(self, now: float) -> SwarmArrays:
        """The swarm state at bridge time ``now``, stamped with the bridge time of the newest
        accepted pose."""
        s = SwarmArrays.empty(self.swarm.size, stamp=self.newest_receive, frame_id=self.frame_id)
        s.role[:] = self._role
        seen = self.accepted > 0
        s.tracked[:] = seen & (now - self.last_receive <= self.params.tracking_timeout)
        s.last_valid_pose_time[:] = np.where(seen, self.last_receive, 0.0)
        s.x[:], s.y[:] = self.position[:, 0], self.position[:, 1]
        s.heading[:] = self.heading
        rows = np.flatnonzero(s.tracked)
        s.vx[rows], s.vy[rows] = self.velocity(rows)
        s.speed[:] = np.hypot(s.vx, s.vy)
        s.moving_direction[:] = np.where(
            s.speed > self.params.min_direction_speed, np.arctan2(s.vy, s.vx), s.heading
        )
        return s


def estimator_from_values(
    values: dict, swarm: SwarmDefinition, arena: ArenaFrame
) -> SwarmEstimator:
    """The estimator from the node's parameter values; ValueError names a bad one."""
    return SwarmEstimator(swarm, from_values(BridgeParams, values), arena, values["frame_id"])
