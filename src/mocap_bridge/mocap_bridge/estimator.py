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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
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
_ABSENT = -2  # the code of a body a frame of a block does not show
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


class FrameStates(NamedTuple):
    """The states the bridge publishes after each frame of a block, in the columns a recorder
    keeps of them (a snapshot's velocities, a regression each, are left to :meth:`snapshot`)."""

    stamp: np.ndarray  # (k,) s, bridge clock: the receive time of the newest kept pose
    x: np.ndarray  # (k, n) m
    y: np.ndarray  # (k, n) m
    tracked: np.ndarray  # (k, n) bool, at the time the block was taken
    seen_any: np.ndarray  # (k,) bool: some body had a valid pose by then (there is a state)


class _Columns(NamedTuple):
    """A list of body names as the estimator reads a frame of it."""

    rows: np.ndarray  # (b,) each named body's row, -1 for one the swarm does not define
    unique: bool  # no body named twice
    known: np.ndarray  # the columns of bodies the swarm defines
    unknown: list[int]  # the others
    take: np.ndarray | slice  # the known columns, a slice when all are (views, not copies)


class _Before(NamedTuple):
    """The estimator's columns a block's states start from."""

    position: np.ndarray  # (n, 2) m, each body's last valid position
    last_receive: np.ndarray  # (n,) s, bridge clock
    seen: np.ndarray  # (n,) bool: a valid pose so far
    newest_receive: float  # s, bridge clock


@dataclass(frozen=True)
class _Poses:
    """A block's poses as the checks read them: as received and in the arena frame."""

    stamp: np.ndarray  # (k,) s, mocap clock
    receive: np.ndarray  # (k,) s, bridge clock
    raw_position: np.ndarray  # (k, b, 3) m, the mocap's coordinates
    raw_orientation: np.ndarray  # (k, b, 4)
    position: np.ndarray  # (k, b, 3) m, arena frame
    orientation: np.ndarray  # (k, b, 4)
    present: np.ndarray  # (k, b) bool

    @property
    def x(self) -> np.ndarray:
        """(k, b) m, arena frame."""
        return self.position[..., 0]

    @property
    def y(self) -> np.ndarray:
        """(k, b) m, arena frame."""
        return self.position[..., 1]

    def piece(self, f0: int, f1: int, cols: np.ndarray | slice) -> "_Poses":
        """Frames f0 to f1 of the columns ``cols``."""
        return _Poses(
            self.stamp[f0:f1],
            self.receive[f0:f1],
            self.raw_position[f0:f1, cols],
            self.raw_orientation[f0:f1, cols],
            self.position[f0:f1, cols],
            self.orientation[f0:f1, cols],
            self.present[f0:f1, cols],
        )


def _previous(mask: np.ndarray) -> np.ndarray:
    """(k, c) the frame of each column's previous true entry before each frame, -1 for none."""
    if len(mask) == 1:
        return np.full(mask.shape, -1)
    latest = np.maximum.accumulate(np.where(mask, np.arange(len(mask))[:, None], -1), axis=0)
    previous = np.empty_like(latest)
    previous[0] = -1
    previous[1:] = latest[:-1]
    return previous


def _preceding(previous: np.ndarray, own: np.ndarray, in_piece: np.ndarray) -> np.ndarray:
    """(k, c) each pose's predecessor's value: of the pose frame ``previous`` of its column
    (``in_piece``, (k,) per frame or (k, c)), or for none the body's own (``own``, (c,))."""
    if len(previous) == 1:
        return own[None, :]
    at = np.maximum(previous, 0)
    values = in_piece[at] if in_piece.ndim == 1 else np.take_along_axis(in_piece, at, axis=0)
    return np.where(previous >= 0, values, own)


def _grown(a: np.ndarray, fill: float) -> np.ndarray:
    """``a`` with as many columns again, filled with ``fill``."""
    return np.hstack((a, np.full(a.shape, fill)))


def _insertion_slots(
    times: np.ndarray,
    keep: np.ndarray,
    new: np.ndarray,
    in_use: Callable[[np.ndarray, np.ndarray], np.ndarray],
) -> tuple[np.ndarray, int, bool]:
    """Where the samples ``keep`` marks ((k, c): frame f's sample of column c, at time new[f])
    go, inserted one after another into rows of sample times ``times`` (c, slots), each into
    its row's oldest slot (np.argmin: the first of equal ones): the (m, c) slots of the first
    m frames, m, and whether the first frame finds a slot still ``in_use`` (old, new) -> bool, so
    that the rows must grow first (then m is 1 and its slots are to be found again).

    One by one, the j-th sample of a row takes the row's j-th oldest slot (the argmin once the
    j - 1 before it are marked taken), as long as every new time exceeds the old times of the
    slots to be taken (kept poses are newer than the row's samples, unless a mocap clock stepped
    back and left newer ones in it): where that is not certain, m is 1. At most as many frames as
    a row has slots."""
    k, c = keep.shape
    cols = np.arange(c)
    rounds = int(keep.sum(axis=0).max()) if k > 1 else 1
    marked = times.copy() if rounds > 1 else times
    order = np.empty((max(rounds, 1), c), dtype=np.intp)  # (j, c): each row's j-th oldest slot
    for j in range(len(order)):
        order[j] = np.argmin(marked, axis=1)
        if j + 1 < rounds:
            marked[cols, order[j]] = math.inf
    rank = np.maximum(np.cumsum(keep, axis=0) - 1, 0) if k > 1 else np.zeros((1, c), np.intp)
    slots = order[rank, cols]
    old = times[cols, slots]
    full = (keep & in_use(old, new[:, None])).any(axis=1)
    m = int(np.argmax(full)) if full.any() else k
    if m == 0:
        return slots[:1], 1, True
    if rounds == 1:
        return slots[:m], m, False
    count = keep[:m].sum(axis=0)
    several = count >= 2
    if several.any():
        least_new = np.where(keep[:m], new[:m, None], math.inf).min(axis=0)
        last_old = times[cols, order[np.maximum(count - 1, 0), cols]]
        if not (least_new[several] > last_old[several]).all():
            m = 1
    return slots[:m], m, False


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
        self._frame_columns: dict[tuple[str, ...], _Columns] = {}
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
        block = PoseBlock(
            np.array([stamp], dtype=np.float64),
            (body,),
            np.array([[position]], dtype=np.float64),
            np.array([[orientation]], dtype=np.float64),
            np.ones((1, 1), dtype=bool),
        )
        code = int(self.add_block(block, (receive_time,), frame_id)[0][0, 0])
        return None if code == _ACCEPTED else REASONS[code]

    def add_frame(
        self, frame: PoseFrame, receive_time: float, frame_id: str | None = None
    ) -> list[tuple[str, Rejection]]:
        """Every body of one multi-body frame, checked and kept together as :meth:`add_pose`
        would take them one by one; the (body, reason) of each dropped pose, in frame order."""
        codes, _ = self.add_block(PoseBlock.of(frame), (receive_time,), frame_id)
        return [
            (body, REASONS[code])
            for body, code in zip(frame.body_names, codes[0].tolist())
            if code != _ACCEPTED
        ]

    def add_block(
        self,
        block: PoseBlock,
        receive_times: float | Sequence[float] | np.ndarray,
        frame_id: str | None = None,
        now: float | None = None,
    ) -> tuple[np.ndarray, FrameStates | None]:
        """The frames of ``block``, received at ``receive_times`` (s, bridge clock, one per frame,
        or one for all),
        each checked and kept exactly as :meth:`add_frame` would take them one after another
        (the same codes, the same state, to the bit); the (k, b) code of each pose (its
        rejection's index in REASONS, -1 kept, -2 absent) and, with ``now`` (s, bridge clock),
        the state published after each frame at that time.

        Frames are taken together while doing so provably changes nothing: up to a frame with a
        dropped pose, a body re-acquired after its first pose of the block, or a window that
        must grow; that frame is then taken alone."""
        k, b = block.present.shape
        receive = np.asarray(receive_times, dtype=np.float64)
        if receive.ndim == 0:
            receive = np.full(k, receive)
        columns = self._columns_of(block.body_names)
        rows = columns.rows
        present = block.present
        codes = np.where(present, _CODE[Rejection.UNKNOWN_BODY], _ABSENT)
        for c in columns.unknown:
            if shown := int(np.count_nonzero(present[:, c])):
                self.unknown[block.body_names[c]] += shown
        before = None  # what the states after each frame start from
        if now is not None:
            before = _Before(
                self.position.copy(),
                self.last_receive.copy(),
                self.accepted > 0,
                self.newest_receive,
            )
        with np.errstate(all="ignore"):  # where mocap enters: into the arena frame, once
            position, orientation = self.arena.from_mocap(block.position, block.orientation)
        poses = _Poses(
            block.stamps, receive, block.position, block.orientation, position, orientation, present
        )
        known = columns.known
        if columns.unique:
            self._take(rows, columns.take, 0, k, poses, frame_id, codes)
        else:  # a body named twice in a frame: its poses one after another, as they would arrive
            for f in range(k):
                for c in known[present[f, known]].tolist():
                    self._take(rows, np.array([c]), f, f + 1, poses, frame_id, codes)
        if now is None or before is None:
            return codes, None
        return codes, self._states(columns, codes == _ACCEPTED, poses, before, now)

    def _columns_of(self, names: tuple[str, ...]) -> _Columns:
        """How a frame naming ``names`` is read. Kept per list of names, since a mocap system
        names the same bodies frame after frame."""
        columns = self._frame_columns.get(names)
        if columns is not None:
            return columns
        rows = np.array([self._row.get(b, -1) for b in names], dtype=np.intp)
        known = np.flatnonzero(rows >= 0)
        if len(self._frame_columns) >= _NAME_LISTS_KEPT:  # bodies flickering in and out of view
            self._frame_columns.clear()
        columns = _Columns(
            rows,
            len(np.unique(rows[known])) == len(known),
            known,
            np.flatnonzero(rows < 0).tolist(),
            slice(None) if len(known) == len(rows) else known,
        )
        self._frame_columns[names] = columns
        return columns

    def _take(
        self,
        rows: np.ndarray,
        cols: np.ndarray | slice,
        f0: int,
        f1: int,
        poses: _Poses,
        frame_id: str | None,
        codes: np.ndarray,
    ) -> None:
        """Frames f0 to f1 of the block's columns ``cols`` (distinct bodies), as many at once as
        give what one by one would; each pose's code into ``codes``."""
        r = rows[cols]
        f = f0
        while f < f1:
            piece = poses.piece(f, min(f1, f + _INITIAL_WINDOW), cols)
            code = self._check(r, piece, frame_id)
            dropped = piece.present & (code != _ACCEPTED)
            clean = f1 - f if not dropped.any() else int(np.argmax(dropped.any(axis=1)))
            if clean == 0:  # a frame with dropped poses, alone: its predecessors were all kept
                self._confirm_clock_steps(r, piece.stamp[0], piece.receive[0], code[0])
                dropped = piece.present[0] & (code[0] != _ACCEPTED)
                np.add.at(self.rejected, (r[dropped], code[0, dropped]), 1)
                keep = (piece.present[0] & (code[0] == _ACCEPTED))[None, :]
                taken = self._keep(r, keep, piece)
            else:
                taken = self._keep(r, piece.present[:clean], piece)
            codes[f : f + taken, cols] = code[:taken]
            f += taken

    def _check(self, rows: np.ndarray, piece: _Poses, frame_id: str | None) -> np.ndarray:
        """The (k, c) code of each pose of ``piece`` (frames one after another, one body per
        column), _ACCEPTED or its rejection's index, each checked against the body's previous
        pose in the piece, or else its last kept one: exact up to and including the first frame
        with a dropped pose (after it, a predecessor may be one that was dropped)."""
        p = self.params
        present = piece.present
        failed: list[tuple[np.ndarray, Rejection]] = []  # each check's mask, in order

        def drop(mask: np.ndarray, reason: Rejection) -> None:
            failed.append((mask, reason))

        stamp, receive = piece.stamp[:, None], piece.receive[:, None]
        x, y = piece.x, piece.y
        with np.errstate(all="ignore"):  # NaN and inf are dropped here, not warned about
            drop(
                ~(
                    np.isfinite(stamp)
                    & np.isfinite(piece.raw_position).all(axis=2)
                    & np.isfinite(piece.raw_orientation).all(axis=2)
                ),
                Rejection.NON_FINITE,
            )
            drop((piece.raw_position == 0.0).all(axis=2), Rejection.ZERO_POSE)
            norm = np.sqrt(np.sum(piece.raw_orientation * piece.raw_orientation, axis=2))
            drop(np.abs(norm - 1.0) > p.quaternion_tolerance, Rejection.BAD_QUATERNION)
            drop(~self.arena.contains(x, y, p.arena_margin), Rejection.OUTSIDE_ARENA)
            drop(stamp - receive > p.max_stamp_lead, Rejection.FUTURE_STAMP)
            previous = _previous(present)
            last_stamp = _preceding(previous, self.last_stamp[rows], piece.stamp)
            drop(stamp <= last_stamp, Rejection.STAMP_NOT_NEWER)
            last_receive = _preceding(previous, self.last_receive[rows], piece.receive)
            tracked = receive - last_receive <= p.tracking_timeout
            allowed = p.max_speed * (stamp - last_stamp) + p.jump_tolerance
            moved = np.hypot(
                x - _preceding(previous, self.position[rows, 0], x),
                y - _preceding(previous, self.position[rows, 1], y),
            )
            seen = (previous >= 0) | (self.accepted[rows] > 0)
            drop(tracked & seen & (moved > allowed), Rejection.JUMP)
        code = np.full(present.shape, _ACCEPTED)
        for mask, reason in reversed(failed):  # the first failed check names it
            np.copyto(code, _CODE[reason], where=mask)
        if frame_id is not None and frame_id != self.frame_id:
            code[:] = _CODE[Rejection.WRONG_FRAME]
        code[~present] = _ABSENT
        return code

    def _confirm_clock_steps(
        self, rows: np.ndarray, stamp: float, receive_time: float, code: np.ndarray
    ) -> None:
        """A not-newer stamp that extends a run of rising stamps (a repeated old frame does not)
        lasting ``clock_step_confirmation`` s: the mocap clock stepped back, and the body is
        re-acquired on the new clock (its pose kept)."""
        old = np.flatnonzero(code == _CODE[Rejection.STAMP_NOT_NEWER])
        if len(old) == 0:
            return
        r = rows[old]
        starts = np.isnan(self._step_since[r]) | (stamp <= self._step_stamp[r])
        self._step_since[r[starts]] = receive_time
        self._step_stamp[r] = stamp
        stepped = ~starts & (
            receive_time - self._step_since[r] >= self.params.clock_step_confirmation
        )
        r = r[stepped]
        self.last_stamp[r] = self.last_receive[r] = -math.inf
        self.clock_steps[r] += 1
        code[old[stepped]] = _ACCEPTED  # every other check had passed, and no jump is checked

    def _keep(self, rows: np.ndarray, keep: np.ndarray, piece: _Poses) -> int:
        """Keep the poses ``keep`` marks ((k, c), of frames one after another, one body per
        column) as one by one would; returns how many leading frames were kept: all, or up to
        the first where doing so at once could differ (a body re-acquired after its first pose
        here, a window that must grow, a slot order not provably argmin's). At least one."""
        p = self.params
        k = len(keep)
        previous = _previous(keep)
        prior = _preceding(previous, self.last_receive[rows], piece.receive)
        reacquired = keep & (piece.receive[:k, None] - prior > p.tracking_timeout)
        if reacquired.any():
            late = (reacquired & (previous >= 0)).any(axis=1)
            if late.any():
                k = int(np.argmax(late))  # >= 1: a late re-acquisition has an earlier pose here
            # re-acquired: old samples would fake a velocity
            self._window_t[rows[reacquired[:k].any(axis=0)]] = -math.inf
        stamp, receive = piece.stamp[:k], piece.receive[:k]
        window, k_window, grow_window = _insertion_slots(
            self._window_t[rows], keep[:k], stamp, lambda old, new: old >= new - p.velocity_window
        )
        ring, k_ring, grow_ring = _insertion_slots(
            self._receive_times[rows], keep[:k], receive, lambda old, new: old > new - 1.0
        )
        k = min(k_window, k_ring)
        if grow_window:
            self._grow_windows()
            window = np.argmin(self._window_t[rows], axis=1)[None, :]
        if grow_ring:
            self._receive_times = _grown(self._receive_times, -math.inf)
            ring = np.argmin(self._receive_times[rows], axis=1)[None, :]
        keep = keep[:k]
        f, c = np.nonzero(keep)
        if len(f) == 0:
            return k
        r = rows[c]
        self._window_t[r, window[f, c]] = stamp[f]
        self._window_x[r, window[f, c]] = piece.x[f, c]
        self._window_y[r, window[f, c]] = piece.y[f, c]
        self._receive_times[r, ring[f, c]] = receive[f]
        cols = np.flatnonzero(keep.any(axis=0))
        last = k - 1 - np.argmax(keep[::-1, cols], axis=0)  # each body's last pose kept here
        r = rows[cols]
        self._step_since[r] = self._step_stamp[r] = math.nan
        self.position[r, 0] = piece.x[last, cols]
        self.position[r, 1] = piece.y[last, cols]
        self.heading[r] = yaw_of(*piece.orientation[last, cols].T)
        self.last_stamp[r] = stamp[last]
        self.last_receive[r] = receive[last]
        self.accepted[rows] += keep.sum(axis=0)
        self.newest_receive = max(self.newest_receive, float(receive[f].max()))
        return k

    def _grow_windows(self) -> None:
        self._window_t = _grown(self._window_t, -math.inf)
        self._window_x = _grown(self._window_x, 0.0)
        self._window_y = _grown(self._window_y, 0.0)

    def _states(
        self,
        columns: _Columns,
        kept: np.ndarray,
        poses: _Poses,
        before: _Before,
        now: float,
    ) -> FrameStates:
        """The state after each frame of a block whose poses ``kept`` marks (k, b), from the
        estimator ``before`` it and each body's latest kept pose: what :meth:`snapshot` would
        publish after each frame, but its velocities."""
        k, b = kept.shape
        position, last_receive, seen, newest_before = before
        latest = np.full((k, self.swarm.size), -1)  # each body's latest kept pose: f * b + column
        key = np.where(kept, np.arange(k)[:, None] * b + np.arange(b), -1)
        rows, known = columns.rows, columns.known
        if columns.unique:
            latest[:, rows[known]] = key[:, known]
        else:  # a body named twice: its later pose
            for c in known.tolist():
                np.maximum(latest[:, rows[c]], key[:, c], out=latest[:, rows[c]])
        latest = np.maximum.accumulate(latest, axis=0)
        has = latest >= 0
        f, c = np.divmod(np.maximum(latest, 0), b)
        receive = np.where(has, poses.receive[f], last_receive)
        seen = has | seen
        stamp = np.maximum.accumulate(np.where(kept.any(axis=1), poses.receive, newest_before))
        return FrameStates(
            np.maximum(stamp, newest_before),
            np.where(has, poses.x[f, c], position[:, 0]),
            np.where(has, poses.y[f, c], position[:, 1]),
            seen & (now - receive <= self.params.tracking_timeout),
            np.asarray(seen.any(axis=1)),
        )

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
        """The swarm state at bridge time ``now`` in the arena frame (named ``arena.name``),
        stamped with the bridge time of the newest accepted pose."""
        s = SwarmArrays.empty(self.swarm.size, stamp=self.newest_receive, frame_id=self.arena.name)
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
