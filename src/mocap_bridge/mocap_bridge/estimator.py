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
from typing import NamedTuple

import numpy as np

from cyborg_common.arena_frame import ArenaFrame
from cyborg_common.config import Defaults
from cyborg_common.mocap_frame import PoseBlock, PoseFrame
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

from .kernel import (
    ACCEPTED,
    DONE,
    GROW_RING,
    GROW_WINDOWS,
    REASONS,
    BlockStates,
    BodyColumns,
    Limits,
    Rejection,
    take_block,
)

DEFAULTS = Defaults("mocap_bridge.yaml", "mocap_bridge")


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


_INITIAL_WINDOW = 64  # samples a body's window holds before it grows (0.5 s at 100 Hz is 50)
_NAME_LISTS_KEPT = 256  # lists of body names whose rows are kept (a frame's, see _rows_of)


class BodyStats(NamedTuple):
    """One body's counters, as the diagnostics report them."""

    accepted: int  # valid poses kept
    rejected: dict[Rejection, int]  # poses dropped, by reason
    clock_steps: int  # times re-acquired on a mocap clock that stepped back
    last_stamp: float  # s, mocap clock, of the last valid pose (-inf before one)
    last_receive: float  # s, bridge clock, when it was received (-inf before one)


class FrameStates(NamedTuple):
    """The states the bridge publishes after each frame of a block, in the columns a recorder
    keeps of them (a snapshot's velocities, a regression each, are left to :meth:`snapshot`)."""

    stamp: np.ndarray  # (k,) s, bridge clock: the receive time of the newest kept pose
    x: np.ndarray  # (k, n) m
    y: np.ndarray  # (k, n) m
    tracked: np.ndarray  # (k, n) bool, at the time the block was taken
    seen_any: np.ndarray  # (k,) bool: some body had a valid pose by then (there is a state)
    heading: np.ndarray  # (k, n) rad


class _Columns(NamedTuple):
    """A list of body names as the estimator reads a frame of it."""

    rows: np.ndarray  # (b,) each named body's row, -1 for one the swarm does not define
    unknown: list[int]  # the columns of the others


def _grown(a: np.ndarray, fill: float) -> np.ndarray:
    """``a`` with as many columns again, filled with ``fill``."""
    return np.hstack((a, np.full(a.shape, fill)))


def _no_states(n: int) -> BlockStates:
    """What the compiled rule writes the states into when none are asked for."""
    none = np.zeros((0, n))
    return BlockStates(
        np.zeros(0), none, none, np.zeros((0, n), bool), np.zeros(0, bool), none, none
    )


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
        self._body = BodyColumns(
            last_stamp=np.full(n, -math.inf),
            last_receive=np.full(n, -math.inf),
            position=np.zeros((n, 2)),
            accepted=np.zeros(n, dtype=np.int64),
            rejected=np.zeros((n, len(REASONS)), dtype=np.int64),  # column: REASONS' index
            clock_steps=np.zeros(n, dtype=np.int64),
            step_since=np.full(n, math.nan),
            step_stamp=np.full(n, math.nan),
            window_t=np.full((n, _INITIAL_WINDOW), -math.inf),
            window_x=np.zeros((n, _INITIAL_WINDOW)),
            window_y=np.zeros((n, _INITIAL_WINDOW)),
            # its oldest overwritten first once more than a second old (the frame rate's window)
            receive_times=np.full((n, _INITIAL_WINDOW), -math.inf),
            ring_next=np.zeros(n, dtype=np.int64),
            newest_receive=np.zeros(1),
            yaw_y=np.zeros(n),
            yaw_x=np.zeros(n),  # atan2(0, 0): a body never seen heads 0 rad
        )
        x0, x1, y0, y1 = arena.bounds
        m = params.arena_margin
        self._limits = tuple(
            Limits(
                params.tracking_timeout,
                params.max_speed,
                params.jump_tolerance,
                params.velocity_window,
                params.quaternion_tolerance,
                params.max_stamp_lead,
                params.clock_step_confirmation,
                x0 - m,
                x1 + m,
                y0 - m,
                y1 + m,
            )
        )
        self._no_states = tuple(_no_states(n))
        self._identity = arena.identity
        body = self._body  # the arrays the compiled rule changes in place, by their names
        self.last_stamp, self.last_receive = body.last_stamp, body.last_receive  # s
        self.position = body.position  # m
        self.accepted, self.rejected, self.clock_steps = (
            body.accepted,
            body.rejected,
            body.clock_steps,
        )
        self._frame_columns: dict[tuple[str, ...], _Columns] = {}
        self._all_present: dict[int, np.ndarray] = {}  # (1, b) all true, by b
        self.unknown: Counter[str] = Counter()
        # the compiled rule, now (from numba's cache, a fraction of a second; compiled cold, a
        # few seconds), not at the first pose a node receives: an empty block of its signature
        self._take(
            np.zeros(0), (), np.zeros((0, 0, 3)), np.zeros((0, 0, 4)), np.zeros((0, 0), bool),
            np.zeros(0), None, None,
        )  # fmt: skip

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
        block = PoseBlock(
            np.array([stamp], dtype=np.float64),
            (body,),
            np.array([[position]], dtype=np.float64),
            np.array([[orientation]], dtype=np.float64),
            np.ones((1, 1), dtype=bool),
        )
        code = int(self.add_block(block, (receive_time,), frame_id)[0][0, 0])
        return None if code == ACCEPTED else REASONS[code]

    def add_frame(
        self, frame: PoseFrame, receive_time: float, frame_id: str | None = None
    ) -> list[tuple[str, Rejection]]:
        """Every body of one multi-body frame, checked and kept together as :meth:`add_pose`
        would take them one by one; the (body, reason) of each dropped pose, in frame order."""
        b = len(frame)
        present = self._all_present.get(b)
        if present is None:
            present = self._all_present[b] = np.ones((1, b), dtype=bool)
        codes, _ = self._take(
            np.array([frame.stamp], dtype=np.float64),
            frame.body_names,
            np.asarray(frame.position, dtype=np.float64).reshape(1, b, 3),
            np.asarray(frame.orientation, dtype=np.float64).reshape(1, b, 4),
            present,
            np.array([receive_time], dtype=np.float64),
            frame_id,
            None,
        )
        if not (codes >= 0).any():
            return []
        return [
            (body, REASONS[code])
            for body, code in zip(frame.body_names, codes[0].tolist(), strict=True)
            if code != ACCEPTED
        ]

    def add_block(
        self,
        block: PoseBlock,
        receive_times: float | Sequence[float] | np.ndarray,
        frame_id: str | None = None,
        now: float | None = None,
    ) -> tuple[np.ndarray, FrameStates | None]:
        """The frames of ``block``, received at ``receive_times`` (s, bridge clock, one per frame,
        or one for all), each checked and kept exactly as :meth:`add_frame` would take them one
        after another, by the same compiled rule (:func:`mocap_bridge.kernel.take_block`); the
        (k, b) code of each pose (its rejection's index in REASONS, -1 kept, -2 absent) and, with
        ``now`` (s, bridge clock), the state published after each frame at that time."""
        receive = np.asarray(receive_times, dtype=np.float64)
        if receive.ndim == 0:
            receive = np.full(len(block), receive)
        return self._take(
            np.asarray(block.stamps, dtype=np.float64),
            block.body_names,
            block.position,
            block.orientation,
            block.present,
            receive,
            frame_id,
            now,
        )

    def _take(
        self,
        stamps: np.ndarray,
        names: tuple[str, ...],
        raw_position: np.ndarray,
        raw_orientation: np.ndarray,
        present: np.ndarray,
        receive: np.ndarray,
        frame_id: str | None,
        now: float | None,
    ) -> tuple[np.ndarray, FrameStates | None]:
        """:meth:`add_block` of a block's arrays (stamps and receive times (k,) s, poses (k, b,
        3) m and (k, b, 4), present (k, b))."""
        k, b = present.shape
        columns = self._columns_of(names)
        for c in columns.unknown:
            if shown := int(np.count_nonzero(present[:, c])):
                self.unknown[names[c]] += shown
        position, orientation = raw_position, raw_orientation
        if not self._identity:
            with np.errstate(all="ignore"):  # where mocap enters: into the arena frame, once
                position, orientation = self.arena.from_mocap(position, orientation)
        n = self.swarm.size
        codes = np.empty((k, b), dtype=np.int64)
        record = now is not None
        states = (
            (
                np.empty(k),
                np.empty((k, n)),
                np.empty((k, n)),
                np.empty((k, n), bool),
                np.empty(k, bool),
                np.empty((k, n)),
                np.empty((k, n)),
            )
            if record
            else self._no_states
        )
        status, f, c = DONE, 0, 0
        while True:
            status, f, c = take_block(
                f,
                c,
                columns.rows,
                present,
                stamps,
                receive,
                raw_position,
                raw_orientation,
                position,
                orientation,
                frame_id is not None and frame_id != self.frame_id,
                self._limits,
                tuple(self._body),
                codes,
                record,
                math.nan if now is None else now,
                states,
            )
            if status == GROW_WINDOWS:
                self._body = self._body._replace(
                    window_t=_grown(self._body.window_t, -math.inf),
                    window_x=_grown(self._body.window_x, 0.0),
                    window_y=_grown(self._body.window_y, 0.0),
                )
            elif status == GROW_RING:  # each ring from its oldest slot on, then the new slots
                ring, slots = self._body.ring_next, self._body.receive_times.shape[1]
                oldest_first = (np.arange(slots) + ring[:, None]) % slots
                times = np.take_along_axis(self._body.receive_times, oldest_first, axis=1)
                self._body = self._body._replace(receive_times=_grown(times, -math.inf))
                ring[:] = slots
            else:
                break
        if not record:
            return codes, None
        stamp, x, y, tracked, seen_any, yaw_y, yaw_x = states
        return codes, FrameStates(stamp, x, y, tracked, seen_any, np.arctan2(yaw_y, yaw_x))

    def _columns_of(self, names: tuple[str, ...]) -> _Columns:
        """How a frame naming ``names`` is read. Kept per list of names, since a mocap system
        names the same bodies frame after frame."""
        columns = self._frame_columns.get(names)
        if columns is not None:
            return columns
        rows = np.array([self._row.get(b, -1) for b in names], dtype=np.intp)
        if len(self._frame_columns) >= _NAME_LISTS_KEPT:  # bodies flickering in and out of view
            self._frame_columns.clear()
        columns = _Columns(rows, np.flatnonzero(rows < 0).tolist())
        self._frame_columns[names] = columns
        return columns

    @property
    def heading(self) -> np.ndarray:
        """(n,) rad, each body's last valid yaw (0 for one never seen)."""
        return np.arctan2(self._body.yaw_y, self._body.yaw_x)

    @property
    def newest_receive(self) -> float:
        """s, bridge time of the newest accepted pose (0 before one)."""
        return float(self._body.newest_receive[0])

    def stats(self, body: str) -> BodyStats | None:
        """A body's counters; None for a body the swarm does not define."""
        row = self._row.get(body)
        if row is None:
            return None
        return BodyStats(
            int(self.accepted[row]),
            {reason: int(c) for reason, c in zip(REASONS, self.rejected[row], strict=True)},
            int(self.clock_steps[row]),
            float(self.last_stamp[row]),
            float(self.last_receive[row]),
        )

    def row(self, body: str) -> int | None:
        """``body``'s row in the estimator's arrays (the swarm's order); None for a body the
        swarm does not define."""
        return self._row.get(body)

    def tracked(self, now: float) -> np.ndarray:
        """(n,) bool: a valid pose of each body arrived within the tracking timeout of ``now``."""
        return (self.accepted > 0) & (now - self.last_receive <= self.params.tracking_timeout)

    def is_tracked(self, body: str, now: float) -> bool:
        """Whether a valid pose of ``body`` arrived within the tracking timeout of ``now``."""
        return bool(now - self.last_receive[self._row[body]] <= self.params.tracking_timeout)

    def frame_rate(self, body: str, now: float) -> float:
        """Valid poses per second over the last second (Hz)."""
        return float(np.count_nonzero(self._body.receive_times[self._row[body]] > now - 1.0))

    @property
    def seen_any(self) -> bool:
        """Whether any body has a valid pose: before that there is no state to speak of."""
        return bool(self.accepted.any())

    def velocity(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """m/s, each row's least-squares slope of its window's positions against their stamps
        (0 with fewer than 3 samples)."""
        newest = self.last_stamp[rows][:, None]
        inside = self._body.window_t[rows] >= newest - self.params.velocity_window
        count = inside.sum(axis=1)
        t = np.where(inside, self._body.window_t[rows] - newest, 0.0)
        x = np.where(inside, self._body.window_x[rows] - self.position[rows, :1], 0.0)
        y = np.where(inside, self._body.window_y[rows] - self.position[rows, 1:], 0.0)
        st, stt = t.sum(axis=1), (t * t).sum(axis=1)
        denom = count * stt - st * st
        fit = (count >= 3) & (denom > 1e-12 * np.maximum(count * stt, 1e-300))
        denom = np.where(fit, denom, 1.0)
        vx = np.where(fit, (count * (t * x).sum(axis=1) - st * x.sum(axis=1)) / denom, 0.0)
        vy = np.where(fit, (count * (t * y).sum(axis=1) - st * y.sum(axis=1)) / denom, 0.0)
        return vx, vy

    def snapshot(self, now: float) -> SwarmArrays:
        """The swarm state at bridge time ``now`` in the arena frame (named ``arena.name``),
        stamped with the bridge time of the newest accepted pose."""
        s = SwarmArrays.empty(self.swarm.size, stamp=self.newest_receive, frame_id=self.arena.name)
        s.role[:] = self._role
        seen = self.accepted > 0
        s.tracked[:] = self.tracked(now)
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
