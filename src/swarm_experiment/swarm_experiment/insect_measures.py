"""The insects' behaviours measured where a recorded run shows them (pure): what the insect model
of arena_sim assumes, estimated from one lab's own tracks and pulses (#39).

Each function takes one cyborg's track (``times`` (k,) s, ``x``, ``y`` (k,) m, ``tracked`` (k,)
bool; a swarm state's columns) and returns one record per event, so an estimate can be
bootstrapped over events (:func:`bootstrap_mean`).

The criteria, stated once:

- motion: the track's velocity over :data:`SMOOTHING_S` (a least-squares slope, as the bridge
  estimates it), its direction the heading of motion, whose turn rate is fitted over
  :data:`TURN_SMOOTHING_S`; walking from above :data:`MOVING_SPEED` until below half of it, on
  the speed over :data:`WALKING_SMOOTHING_S` (a resting marker's noise stays under it in a 10 Hz
  /swarm/state);
- a response to a pulse: within :data:`RESPONSE_WINDOW_S` of its onset the walking insect starts
  a turn (faster than :data:`TURNING_RATE`, through at least :data:`MIN_TURN`) or a speed-up (to
  1.5 times its speed before the pulse, for :data:`MIN_FASTER_S`); its latency is the first;
- the turn: the stretch of turning that begins in that window, between the instants its rate is
  half its peak; its angle, its rate (angle over time) and its radius of curvature (path over
  angle);
- the forward walking (``run_distance``, as Erickson et al. 2015 measure it and arena_sim's
  model means it: the turn included): from the turn's start (or the latency, without a turn),
  on after the turn's end while faster than halfway from the speed before the pulse to the
  run's peak, until the next pulse or :data:`RUN_LIMIT_S`; its distance and speed;
- walking and resting bouts: stretches walking or not; the first and last of a track are cut
  by its ends and are not counted, nor any a lost marker cuts;
- habituation, without a model: the share of measured pulses responded to, by how many pulses
  the same insect had in the :data:`RECENT_S` before each (:data:`RECENT_PULSES`) and by the rest
  since its last one (:data:`REST_S`);
- a meeting: two tracked insects' centres come within :data:`ANTENNAL_REACH_M`, the other
  within :data:`AHEAD` of the one's direction of motion (after being :data:`TOUCH_M` further
  apart); for each one
  walking then, within :data:`MEETING_WINDOW_S`: it stopped (walking no more), it turned away
  (its direction of motion :data:`AWAY_TURN` further from the other's bearing), and whether the
  two touched (centres within :data:`TOUCH_M`);
- near walls: a visit is a stretch of walking with the centre within :data:`WALL_NEAR_M` of a
  wall or rock (until :data:`TOUCH_M` further; the arena's distance and outward normal at each
  sample); its duration, and the share of it moving along the surface (within :data:`ALONG` of
  its tangent); and the share of an insect's walking time spent that near (thigmotaxis). Visits
  cut by the track's ends or a lost marker are left out.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:  # a run's record, read only here (no import of the metrics at run time)
    from .metrics import RunData

__all__ = [
    "Bout",
    "Estimate",
    "LabMeasures",
    "Meeting",
    "Motion",
    "PulseHistory",
    "PulseResponse",
    "WallVisit",
    "bootstrap_mean",
    "bouts",
    "estimate_of",
    "habituation",
    "lab_measures",
    "meetings",
    "motion_of",
    "pulse_history",
    "pulse_responses",
    "wall_visits",
]

SMOOTHING_S = 0.5  # s of track the velocity is fitted over (1 mm noise: about 1 mm/s left)
WALKING_SMOOTHING_S = 1.0  # s: the speed walking is told by (10 Hz, 1 mm: under 4 mm/s of noise)
TURN_SMOOTHING_S = 1.0  # s of the direction of motion the turn rate is fitted over
TURNING_RATE = math.radians(10.0)  # rad/s: turning faster than this is turning
MIN_TURN = math.radians(
    45.0
)  # rad: a turn turns at least this far (the free walk's noise seldom does)
MIN_FASTER_S = 0.3  # s a speed-up must last to be a response
MOVING_SPEED = 0.008  # m/s: walking begins above this speed and ends below half of it
RESPONSE_WINDOW_S = 1.0  # s after a pulse's onset within which a response begins
RUN_LIMIT_S = 10.0  # s: a run is not followed beyond this
ANTENNAL_REACH_M = (
    0.10  # m between centres: the antennae meet a neighbour (arena_sim's avoid_range)
)
TOUCH_M = 0.03  # m between centres: the bodies touch (a body's width)
AHEAD = 1.2  # rad either side of the direction of motion: what the antennae reach (avoid_cone)
MEETING_WINDOW_S = 3.0  # s after a meeting begins in which its outcome is read (at 3 cm/s, 9 cm)
AWAY_TURN = math.radians(30.0)  # rad turned away from the other: a turn away
WALL_NEAR_M = 0.05  # m from the centre to a wall or rock: body or antennae at its surface
ALONG = math.radians(30.0)  # rad either side of a surface's tangent: walking along it
RECENT_S = 60.0  # s before a pulse in which the insect's earlier pulses count as recent
# the habituation table's bins: recent pulses (least, most) and s of rest since the last pulse
RECENT_PULSES = ((0, 0), (1, 2), (3, 5), (6, math.inf))
REST_S = ((0.0, 5.0), (5.0, 30.0), (30.0, 120.0), (120.0, math.inf))


class Motion(NamedTuple):
    """A track's motion at each sample (NaN where it is not known)."""

    speed: np.ndarray  # (k,) m/s
    direction: np.ndarray  # (k,) rad, unwrapped: its differences are the turns
    turn_rate: np.ndarray  # (k,) rad/s, signed (positive: counter-clockwise)
    walking: np.ndarray  # (k,) bool (:func:`walking_of` the speed over WALKING_SMOOTHING_S)


class PulseResponse(NamedTuple):
    """What a pulse did (NaN for what it did not)."""

    time: float  # s, the pulse's onset
    kind: int  # cyborg_common.contract.StimulusKind
    amplitude: float  # V (NaN when the record does not say)
    responded: bool
    latency: float  # s
    turn_angle: float  # rad, signed
    turn_rate: float  # rad/s, unsigned
    turn_radius: float  # m, radius of curvature of the turn's path
    run_distance: float  # m
    run_speed: float  # m/s


class Meeting(NamedTuple):
    """One insect's side of a meeting with another."""

    time: float  # s, when their centres came within antennal reach
    stopped: bool
    turned_away: bool
    touched: bool


class WallVisit(NamedTuple):
    """One stretch of walking near a wall or rock."""

    time: float  # s, when it began
    duration: float  # s
    along: float  # share of its samples moving along the surface


class PulseHistory(NamedTuple):
    """What came before a pulse, on the same insect."""

    recent: int  # its pulses in the RECENT_S before this one's onset
    rest: float  # s since its last pulse's onset (inf for its first)


def pulse_history(onsets: np.ndarray, time: float) -> PulseHistory:
    """The history before a pulse at ``time`` (s) of an insect pulsed at ``onsets`` (sorted s)."""
    before = int(np.searchsorted(onsets, time, side="left"))
    recent = before - int(np.searchsorted(onsets, time - RECENT_S, side="left"))
    return PulseHistory(recent, float(time - onsets[before - 1]) if before else math.inf)


class Bout(NamedTuple):
    """One complete walking or resting bout."""

    start: float  # s
    duration: float  # s
    walking: bool


def _local_slopes(
    t: np.ndarray, v: np.ndarray, valid: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> np.ndarray:
    """(k,) the least-squares slope of ``v`` against ``t`` over samples lo[i]:hi[i] of those
    ``valid``, from running sums (NaN with fewer than 3)."""
    w = valid.astype(float)
    tv, vv = np.where(valid, t, 0.0), np.where(valid, v, 0.0)

    def window_sum(a: np.ndarray) -> np.ndarray:
        c = np.concatenate(([0.0], np.cumsum(a)))
        return c[hi] - c[lo]

    n, st, sv = window_sum(w), window_sum(tv), window_sum(vv)
    stt, stv = window_sum(tv * tv), window_sum(tv * vv)
    denom = n * stt - st * st
    ok = (n >= 3) & (denom > 1e-12 * np.maximum(n * stt, 1e-300))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(ok, (n * stv - st * sv) / np.where(ok, denom, 1.0), np.nan)


def motion_of(times: np.ndarray, x: np.ndarray, y: np.ndarray, tracked: np.ndarray) -> Motion:
    """The track's speed, direction of motion and turn rate at each sample: each a least-squares
    slope over the :data:`SMOOTHING_S` around it (untracked samples are not used; where fewer
    than 3 remain, NaN)."""
    t = times - times[0] if len(times) else times

    def window(span: float) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.searchsorted(times, times - span / 2, side="left"),
            np.searchsorted(times, times + span / 2, side="right"),
        )

    vx, vy = (_local_slopes(t, c, tracked, *window(SMOOTHING_S)) for c in (x, y))
    speed = np.hypot(vx, vy)
    direction = np.arctan2(vy, vx)
    known = np.isfinite(direction)
    if known.any():
        direction[known] = np.unwrap(direction[known])
    turn_rate = _local_slopes(t, np.where(known, direction, 0.0), known, *window(TURN_SMOOTHING_S))
    steady = np.hypot(*(_local_slopes(t, c, tracked, *window(WALKING_SMOOTHING_S)) for c in (x, y)))
    return Motion(speed, direction, turn_rate, walking_of(steady))


def _latched(on: np.ndarray, off: np.ndarray) -> np.ndarray:
    """(k,) bool: true from each sample ``on`` until the next ``off`` (hysteresis: noise about
    one threshold does not flicker the state); false before the first of either."""
    last = np.maximum.accumulate(np.where(on | off, np.arange(len(on)), -1))
    return np.where(last >= 0, on[np.maximum(last, 0)], False)


def walking_of(speed: np.ndarray) -> np.ndarray:
    """(k,) bool: walking, from above MOVING_SPEED until below half of it (NaN speeds keep the
    state before them)."""
    return _latched(speed > MOVING_SPEED, speed < MOVING_SPEED / 2)


def _path(times: np.ndarray, speed: np.ndarray, a: int, b: int) -> float:
    """m walked from sample a to b: the smoothed speed integrated (summing the frame-to-frame
    steps would add up the marker noise)."""
    return float(np.sum(np.nan_to_num(speed[a:b]) * np.diff(times[a : b + 1])))


def _stretch(flags: np.ndarray, start: int) -> int:
    """The last index of the run of true ``flags`` that begins at ``start``."""
    ends = np.flatnonzero(~flags[start:])
    return start + (int(ends[0]) - 1 if len(ends) else len(flags) - start - 1)


def pulse_responses(
    times: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    tracked: np.ndarray,
    pulses: Sequence[tuple[float, int, float]],
) -> list[PulseResponse]:
    """Each pulse's response (the module's criteria), in time order; ``pulses``: (onset s,
    StimulusKind, amplitude V) of each pulse this cyborg received. A pulse without a tracked
    second before it and a response window after it is not measured (it is not returned)."""
    m = motion_of(times, x, y, tracked)
    onsets = sorted(pulses)
    out = []
    for n, (onset, kind, amplitude) in enumerate(onsets):
        nxt = onsets[n + 1][0] if n + 1 < len(onsets) else math.inf
        before = (times >= onset - 1.0) & (times < onset)
        after = np.flatnonzero((times >= onset) & (times <= onset + RESPONSE_WINDOW_S))
        if before.sum() < 3 or not tracked[before].all() or len(after) < 3:
            continue
        if not tracked[after].all():
            continue
        speed_before = float(np.mean(m.speed[before]))
        moving = m.walking
        turning = moving & (np.abs(m.turn_rate) > TURNING_RATE)
        faster = moving & (m.speed > 1.5 * speed_before)
        window = after.tolist()
        turned = [i for i in window if turning[i] and _turned(m, turning, i) >= MIN_TURN]
        sped = [i for i in window if faster[i] and _lasts(times, faster, i) >= MIN_FASTER_S]
        start = np.array(sorted(turned[:1] + sped[:1]), dtype=int)
        if not len(start):
            out.append(PulseResponse(onset, kind, amplitude, False, *[math.nan] * 6))
            continue
        s = int(start[0])
        limit = np.flatnonzero(times < min(nxt, onset + RUN_LIMIT_S))[-1]
        angle = rate = radius = math.nan
        walk_start = run_start = s
        if turned:
            # the turn between the instants its rate is half its peak (the smoothing spreads
            # its start and end alike, so the angle and the run are not cut short)
            s = turned[0]
            e = min(_stretch(turning, s), limit)
            rate_of = np.nan_to_num(np.abs(m.turn_rate[s : e + 1]))
            if e > s:
                fast = np.flatnonzero(rate_of >= max(TURNING_RATE, float(rate_of.max()) / 2))
                s, e = s + int(fast[0]), s + int(fast[-1])
            angle = float(m.direction[e] - m.direction[s])
            span = times[e] - times[s]
            rate = abs(angle) / span if span > 0 else math.nan
            radius = _path(times, m.speed, s, e) / abs(angle) if angle else math.nan
            walk_start, run_start = s, e
        e = _run_end(m.speed, run_start, limit, speed_before)
        run = _path(times, m.speed, walk_start, e)
        span = times[e] - times[walk_start]
        out.append(
            PulseResponse(
                onset,
                kind,
                amplitude,
                True,
                float(times[int(start[0])] - onset),
                angle,
                rate,
                radius,
                run,
                run / span if span > 0 else math.nan,
            )
        )
    return out


def _run_end(speed: np.ndarray, start: int, limit: int, before: float) -> int:
    """The last sample of the evoked run from ``start``: while faster than halfway from the speed
    before the pulse to the run's peak (and walking), at most to ``limit``."""
    if limit <= start:
        return start
    peak = float(np.nanmax(speed[start : limit + 1]))
    slower = np.flatnonzero(~(speed[start : limit + 1] > max((peak + before) / 2, MOVING_SPEED)))
    return (
        start + int(slower[0]) - 1
        if len(slower) and slower[0] > 0
        else (start if len(slower) else limit)
    )


def _turned(m: Motion, turning: np.ndarray, i: int) -> float:
    """rad turned over the stretch of turning that sample i is in, from i on."""
    return abs(float(m.direction[_stretch(turning, i)] - m.direction[i]))


def _lasts(times: np.ndarray, flags: np.ndarray, i: int) -> float:
    """s the stretch of true ``flags`` from sample i lasts."""
    return float(times[_stretch(flags, i)] - times[i])


def _complete_stretches(state: np.ndarray) -> list[tuple[int, int]]:
    """(first, after last) sample of each stretch of one known ``state`` (>= 0; -1: not known)
    that is complete: a change of state, or of knowing it, ends a stretch, and one cut by the
    track's ends or by not knowing (a lost marker) has no known length."""
    edges = np.flatnonzero(np.diff(state)) + 1
    starts, ends = np.concatenate(([0], edges)), np.concatenate((edges, [len(state)]))
    return [
        (int(a), int(b))
        for a, b in zip(starts, ends, strict=True)
        if a > 0 and b < len(state) and min(state[a - 1], state[a], state[b]) >= 0
    ]


def bouts(times: np.ndarray, x: np.ndarray, y: np.ndarray, tracked: np.ndarray) -> list[Bout]:
    """The track's complete walking and resting bouts (the first and the last, cut by the
    track's ends, and any that a lost marker cuts are left out)."""
    m = motion_of(times, x, y, tracked)
    state = np.where(np.isfinite(m.speed) & tracked, m.walking.astype(int), -1)
    return [
        Bout(float(times[a]), float(times[b] - times[a]), bool(state[a]))
        for a, b in _complete_stretches(state)
    ]


def meetings(
    times: np.ndarray,
    track: tuple[np.ndarray, np.ndarray, np.ndarray],
    other: tuple[np.ndarray, np.ndarray, np.ndarray],
    motion: Motion | None = None,
) -> list[Meeting]:
    """Each meeting of an insect with another (the module's criteria), from its side, if it was
    walking then: ``track`` and ``other`` are (x, y, tracked), each (k,), on the same ``times``;
    ``motion``: the track's :func:`motion_of`, when it is known already."""
    (x, y, tracked), (ox, oy, otracked) = track, other
    m = motion or motion_of(times, x, y, tracked)
    walking = m.walking
    both = tracked & otracked
    distance = np.where(both, np.hypot(ox - x, oy - y), np.inf)
    with np.errstate(invalid="ignore"):  # no direction while still: not ahead
        ahead = np.abs(np.angle(np.exp(1j * (np.arctan2(oy - y, ox - x) - m.direction)))) < AHEAD
    near = _latched((distance < ANTENNAL_REACH_M) & ahead, distance > ANTENNAL_REACH_M + TOUCH_M)
    onsets = np.flatnonzero(near[1:] & ~near[:-1] & both[:-1]) + 1
    out = []
    for i in onsets:
        if not walking[i] or not np.isfinite(m.direction[i]):
            continue
        window = np.flatnonzero((times >= times[i]) & (times <= times[i] + MEETING_WINDOW_S))
        bearing = np.arctan2(oy[window] - y[window], ox[window] - x[window])
        # how far the direction of motion points from the other, at the onset and after it
        off = np.abs(np.angle(np.exp(1j * (m.direction[window] - bearing))))
        # where it moves: its direction of motion is more than the marker's noise
        moving = walking[window] & (m.speed[window] > MOVING_SPEED) & np.isfinite(off)
        out.append(
            Meeting(
                float(times[i]),
                bool((~walking[window]).any()),
                bool(moving.any() and np.max(off[moving]) >= off[0] + AWAY_TURN),
                bool((distance[window] < TOUCH_M).any()),
            )
        )
    return out


def wall_visits(
    times: np.ndarray,
    track: tuple[np.ndarray, np.ndarray, np.ndarray],
    wall_distance: np.ndarray,
    wall_normal: np.ndarray,
    motion: Motion | None = None,
) -> tuple[list[WallVisit], float, float]:
    """The track's complete visits to walls and rocks (the module's criteria), and its walking
    time (s) near them and in all: ``track`` is (x, y, tracked), ``wall_distance`` (k,) m from
    the centre to the nearest wall or rock and ``wall_normal`` (k, 2) its unit normal pointing
    away (the distance not finite where neither is known); ``motion``: the track's
    :func:`motion_of`, when it is known."""
    x, y, tracked = track
    m = motion or motion_of(times, x, y, tracked)
    known = tracked & np.isfinite(m.speed) & np.isfinite(wall_distance)
    walking = known & m.walking
    dt = np.diff(times, append=times[-1]) if len(times) else times
    with np.errstate(invalid="ignore"):
        # from within WALL_NEAR_M until a body's width further (a walk along a wall at about that
        # distance does not flicker in and out)
        near = walking & _latched(
            wall_distance < WALL_NEAR_M, wall_distance > WALL_NEAR_M + TOUCH_M
        )
        # along the surface: the motion's component across it (on the normal) is small
        across = np.abs(
            np.cos(m.direction) * wall_normal[:, 0] + np.sin(m.direction) * wall_normal[:, 1]
        )
    state = np.where(known, near.astype(int), -1)
    visits = [
        WallVisit(
            float(times[a]),
            float(times[b] - times[a]),
            float(np.mean(across[a:b] < math.sin(ALONG))),
        )
        for a, b in _complete_stretches(state)
        if state[a] == 1
    ]
    return visits, float(np.sum(dt[near])), float(np.sum(dt[walking]))


def bootstrap_mean(
    values: Sequence[float],
    statistic: Callable[[np.ndarray], float] = np.mean,
    resamples: int = 2000,
    seed: int = 1,
) -> tuple[float, float, float]:
    """The ``statistic`` of ``values`` (NaN ones left out) and its 95 % percentile bootstrap
    interval: (estimate, low, high); NaN for no values."""
    v = np.asarray([u for u in values if math.isfinite(u)], dtype=float)
    if not len(v):
        return (math.nan, math.nan, math.nan)
    rng = np.random.default_rng(seed)
    draws = [statistic(rng.choice(v, len(v))) for _ in range(resamples)]
    low, high = np.percentile(draws, [2.5, 97.5])
    return (float(statistic(v)), float(low), float(high))


class Estimate(NamedTuple):
    """One behaviour's estimate over the events that show it."""

    value: float  # NaN without events
    low: float  # 95 % bootstrap interval
    high: float
    events: int  # how many it rests on


def estimate_of(
    values: Sequence[float], statistic: Callable[[np.ndarray], float] = np.mean
) -> Estimate:
    """The ``statistic`` of the finite ``values``, its bootstrap interval and their number."""
    known = [v for v in values if math.isfinite(v)]
    return Estimate(*bootstrap_mean(known, statistic), len(known))


def habituation(
    responded: Sequence[bool], history: Sequence[PulseHistory]
) -> dict[str, dict[str, Estimate]]:
    """The share of pulses responded to (``responded``, each with its ``history``), by recent
    pulses and by rest since the last: {"recent pulses": {bin: Estimate}, "rest since the last
    pulse": {bin: Estimate}}, a bin without pulses left out."""

    def label(low: float, high: float, unit: str) -> str:
        if high == math.inf:
            return f"{low:g}{unit} or more"
        return f"{low:g}{unit}" if low == high else f"{low:g} to {high:g}{unit}"

    def table(of: Callable[[PulseHistory], float], bins: Sequence[tuple[float, float]], unit: str,
              upper_open: bool) -> dict[str, Estimate]:  # fmt: skip
        out = {}
        for low, high in bins:
            inside = [
                float(r)
                for r, h in zip(responded, history, strict=True)
                if low <= of(h) and (of(h) < high if upper_open else of(h) <= high)
            ]
            if inside:
                out[label(low, high, unit)] = estimate_of(inside)
        return out

    return {
        "recent pulses": table(lambda h: h.recent, RECENT_PULSES, "", upper_open=False),
        "rest since the last pulse": table(lambda h: h.rest, REST_S, " s", upper_open=True),
    }


class LabMeasures(NamedTuple):
    """A run's insects, measured (each estimate over all its cyborgs' events)."""

    responded: dict[int, Estimate]  # by StimulusKind: the share of pulses responded to
    latency: Estimate  # s
    turn_angle: Estimate  # rad, unsigned
    turn_rate: Estimate  # rad/s
    turn_radius: Estimate  # m
    run_distance: Estimate  # m
    run_speed: Estimate  # m/s
    walk_bout: Estimate  # s
    rest_bout: Estimate  # s
    stopped_at_meeting: Estimate  # share of meetings
    turned_away_at_meeting: Estimate
    touched_at_meeting: Estimate


def lab_measures(run: RunData) -> LabMeasures:
    """Every behaviour of this module over a run's cyborgs: their tracks (the recorded swarm
    states) and the pulses applied to them (each taken at the time its acknowledgement was
    read: within a link tick of its onset)."""
    responses: list[PulseResponse] = []
    found: list[Bout] = []
    met: list[Meeting] = []
    columns = range(len(run.ids))
    for c in columns:
        cid = int(run.ids[c])
        track = (run.times, run.x[:, c], run.y[:, c], run.tracked[:, c])
        pulses = [(p.time, p.kind, p.amplitude) for p in run.applied if p.cyborg_id == cid]
        responses += pulse_responses(*track, pulses)
        found += bouts(*track)
        motion = motion_of(*track)
        for o in columns:
            if o != c:
                other = (run.x[:, o], run.y[:, o], run.tracked[:, o])
                met += meetings(run.times, track[1:], other, motion)
    shown = [r for r in responses if r.responded]
    return LabMeasures(
        {
            kind: estimate_of([float(r.responded) for r in responses if r.kind == kind])
            for kind in sorted({r.kind for r in responses})
        },
        estimate_of([r.latency for r in shown]),
        estimate_of([abs(r.turn_angle) for r in shown]),
        estimate_of([r.turn_rate for r in shown]),
        estimate_of([r.turn_radius for r in shown]),
        estimate_of([r.run_distance for r in shown]),
        estimate_of([r.run_speed for r in shown]),
        estimate_of([b.duration for b in found if b.walking]),
        estimate_of([b.duration for b in found if not b.walking]),
        estimate_of([float(m.stopped) for m in met]),
        estimate_of([float(m.turned_away) for m in met]),
        estimate_of([float(m.touched) for m in met]),
    )
