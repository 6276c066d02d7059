"""The insect model's values that recorded runs determine (pure): a lab's insects, fitted (#39).

Each estimator reads the behaviour where a run shows it (:mod:`swarm_experiment.insect_measures`)
and inverts arena_sim's model of it, with the model's other values at the ``default``:

- ``response_probability``: antennal pulses at or above ``min_response_voltage`` with no other
  pulse to that insect within :data:`ISOLATION_S` before or after (a pulse during a response
  re-triggers it, and cuts what can be measured of it), a response being a turn (an antennal
  response turns); the turns a free walk makes anyway are counted the same way at sham onsets
  midway between pulses at least :data:`SHAM_GAP_S` apart, a share f; with R(H) the
  responsiveness the model gives each pulse from that insect's pulse history (habituation),
  E[turned] = p R + (1 - p R) f, so p = (sum(turned) - f n) / ((1 - f) sum(R)): the mean of
  the individuals' probabilities;
- the response table (``turn_angle_*``, ``turn_rate_*``, ``run_distance_*``, ``run_speed_*``):
  over the same isolated pulses, both of the source's rows times the median ratio of each
  measured response to the table's
  value at its pulse's amplitude, so the source's amplitude dependence is kept; walks and speeds
  over the ground's speed scale there when the arena is known;
- ``rest_bout_mean``, ``walk_bout_mean``, ``neighbour_rest_gain``, ``shelter_rest_factor``: the
  joint maximum likelihood of the model's bout hazards (a rest ends at 1 / (mean x f), a walk
  at f / mean, f = (1 + gain x neighbours within ``avoid_range``) x the shelter's factor within
  ``shelter_range`` of a wall or rock), over the samples no pulse disturbs (:data:`UNDISTURBED_S`
  after one, and :data:`LEAD_S` before it, where the centred windows of the measured motion
  already hold its response) grouped by neighbours and shelter, without the stops that follow a
  meeting (those are the next estimate's); the gain is fitted where 20 bouts end among
  neighbours, the factor where 20 end in shelter (the arena known);
- ``contact_stop_probability``: the share of undisturbed meetings of walking insects after which
  they stopped a body length or more apart (still while touching, an insect is blocked or
  climbed), less the walk-to-rest chance over the same window: (share - q) / (1 - q).

- ``walk_speed_median``, ``walk_speed_sigma``: each insect's median speed over the samples it
  walks freely (undisturbed, no neighbour within ``avoid_range``, its antennae clear of walls
  and rocks, on flat ground, over the ground's speed scale when the arena is known): their median,
  and their log-spread from the interquartile range (IQR / 1.349, which the model's clip to
  ``walk_speed_min`` .. ``walk_speed_max`` leaves alone), over the insects with
  :data:`FREE_WALK_S` or more of it;
- ``turn_noise``, ``turn_tau``: the model's free turning is an Ornstein-Uhlenbeck turn rate
  (variance turn_noise^2, correlation time turn_tau); over the same free samples, the recorded
  heading's turn rate w (over the ground's turning scale) has autocovariance
  C(L) = turn_noise^2 exp(-L / turn_tau) at the lags L1 < L2 of :data:`TURN_LAGS_S` (the
  heading's noise correlates consecutive w only), so rho = C(L2) / C(L1) gives
  turn_tau = -(L2 - L1) / ln rho and turn_noise^2 = C(L1) exp(L1 / turn_tau); events are the
  insects with :data:`TURN_PAIRS` pairs or more at each lag.

A value rests on the events named beside it; with fewer than :data:`MIN_EVENTS` it is not
determined and the default stays. Every interval is a 95 % bootstrap over events.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize

from arena_sim.arena import Arena
from arena_sim.model import InsectModel, Response
from cyborg_common.contract import StimulusKind

from .entanglement import MIN_EPISODE_S
from .insect_measures import (
    ANTENNAL_REACH_M,
    MEETING_WINDOW_S,
    SMOOTHING_S,
    TURN_SMOOTHING_S,
    WALKING_SMOOTHING_S,
    Bout,
    Estimate,
    Meeting,
    PulseHistory,
    PulseResponse,
    WallVisit,
    bouts,
    estimate_of,
    habituation,
    meetings,
    motion_of,
    pulse_history,
    pulse_responses,
    wall_visits,
)
from .metrics import RunData, last_at_each_time, overlapping_episodes

__all__ = ["MIN_EVENTS", "TABLE_ROWS", "Fit", "FittedValue", "Walls", "fit_runs", "walls"]

MIN_EVENTS = 20  # events an estimate needs before it replaces the default
UNDISTURBED_S = 10.0  # s after a pulse in which an insect's bouts and meetings are not its own
# s before a pulse whose measured motion already holds the response: the motion is fitted over
# windows centred on each sample, so a response's start shows half a window early
LEAD_S = max(SMOOTHING_S, TURN_SMOOTHING_S, WALKING_SMOOTHING_S) / 2
ISOLATION_S = 8.0  # s without another pulse either side: a response measured whole (its walk)
TOUCHING_M = 0.0625  # m between centres: within a body length, two may be entangled
SHAM_GAP_S = 10.0  # s between pulses that hold a sham onset midway (5 s clear of each)
RESAMPLES = 1000
MAX_NEIGHBOURS = 6  # neighbour counts above this are pooled with it
GROUPS = 2 * (MAX_NEIGHBOURS + 1)  # (neighbours, sheltered) classes of the bout samples
FREE_WALK_S = 3.0  # s of free walking an insect's walking speed rests on
FLAT_GRADE = 0.02  # rise per run under which the ground is flat (the slope's speed loss < 2 %)
TURN_LAGS_S = (0.2, 0.6)  # s: the turn rate's autocovariance lags (2 steps or more: clear of
# the heading noise, which correlates consecutive turn rates only), about turn_tau / 2 apart
TURN_PAIRS = 10  # lag pairs an insect's turning needs to count as an event
ANTENNAL = (int(StimulusKind.LEFT), int(StimulusKind.RIGHT))
TABLE_ROWS = {  # the response table's measures and the model's two rows of each
    "turn_angle": ("turn_angle_low_deg", "turn_angle_high_deg"),
    "turn_rate": ("turn_rate_low_deg_s", "turn_rate_high_deg_s"),
    "run_distance": ("run_distance_low", "run_distance_high"),
    "run_speed": ("run_speed_low", "run_speed_high"),
}


class FittedValue(NamedTuple):
    """One model parameter as the runs determine it, or why they do not."""

    name: str  # the InsectModel field
    value: float | None  # None: not determined, the default stays
    default: float
    low: float  # 95 % interval (NaN when not determined)
    high: float
    events: int
    basis: str  # what it rests on


class _Pulse(NamedTuple):
    response: PulseResponse
    responsiveness: float  # the model's R(H) for this pulse (NaN at a sham onset)
    ground: float  # the ground's speed scale where it was given
    sham: bool = False  # no pulse: what a free walk turns anyway


class _Undisturbed(NamedTuple):
    """One insect's undisturbed samples; a group is 2 x neighbours + sheltered (:func:`_groups`)."""

    rest_exposure: np.ndarray  # (GROUPS,) s resting in each group
    walk_exposure: np.ndarray  # (GROUPS,) s walking
    rests_ended: np.ndarray  # (GROUPS,) rests that ended, by the group they ended in
    walks_ended: np.ndarray  # (GROUPS,)
    meetings: list[bool]  # stopped, for each undisturbed meeting
    meeting_group: list[int]  # the group at each of them
    walk_speed: float  # m/s, the median free walking speed over the ground's scale (NaN: too few)
    turn_lags: np.ndarray  # (len(TURN_LAGS_S), 3): sum of w_k w_k+L, its count, L (s); free walking
    wall_visits: list[WallVisit]  # undisturbed walking near walls and rocks (the arena known)
    walking_near_walls: tuple[float, float]  # s of undisturbed walking near them, and in all


def _bootstrap(
    values: np.ndarray, statistic: Callable[[np.ndarray], float], seed: int = 1
) -> tuple[float, float]:
    rng = np.random.default_rng(seed)
    draws = [statistic(values[rng.integers(0, len(values), len(values))]) for _ in range(RESAMPLES)]
    low, high = np.nanpercentile(draws, [2.5, 97.5])
    return float(low), float(high)


def _responsiveness(model: InsectModel, times: np.ndarray) -> np.ndarray:
    """(k,) R(H) at each of an insect's pulses (sorted times, s): H counts every pulse so far,
    this one too, each decayed with ``habituation_tau``, as the engine counts them."""
    h = np.zeros(len(times))
    for k in range(len(times)):
        h[k] = (np.exp(-(times[k] - times[: k + 1]) / model.habituation_tau)).sum()
    m = model
    return m.habituation_floor + (1 - m.habituation_floor) / (1 + h / m.habituation_half)


def _neighbours(run: RunData, c: int) -> np.ndarray:
    """(k, n) m from cyborg column ``c`` to each other tracked one at each sample (inf for
    itself and the untracked)."""
    d = np.hypot(run.x - run.x[:, c : c + 1], run.y - run.y[:, c : c + 1])
    d = np.where(run.tracked & np.isfinite(d), d, np.inf)
    d[:, c] = np.inf
    return d


def _groups(model: InsectModel, d: np.ndarray, wall: np.ndarray) -> np.ndarray:
    """(k,) each sample's bout group for one cyborg: 2 x its neighbours within ``avoid_range``
    (``d``: :func:`_neighbours`; at most MAX_NEIGHBOURS) + 1 within ``shelter_range`` of a wall
    or rock (``wall``: m to the nearest, inf where the arena or the position is not known)."""
    n = np.minimum((d < model.avoid_range).sum(axis=1), MAX_NEIGHBOURS)
    return 2 * n + (wall < model.shelter_range)


def _bout_factor(gain: float, shelter: float) -> np.ndarray:
    """(GROUPS,) the model's bout factor f of each group: (1 + gain x neighbours) x shelter when
    sheltered (a rest ends at 1 / (mean x f), a walk at f / mean)."""
    group = np.arange(GROUPS)
    return (1.0 + gain * (group // 2)) * np.where(group % 2 == 1, shelter, 1.0)


def _cyborg(
    model: InsectModel, arena: Arena | None, run: RunData, c: int
) -> tuple[list[_Pulse], list[tuple[bool, PulseHistory]], _Undisturbed]:
    cid = int(run.ids[c])
    times, x, y, tracked = run.times, run.x[:, c], run.y[:, c], run.tracked[:, c]
    given = sorted((p.time, p.kind, p.amplitude) for p in run.applied if p.cyborg_id == cid)
    onsets = np.array([t for t, _, _ in given])
    r_of = dict(zip(onsets.tolist(), _responsiveness(model, onsets).tolist(), strict=True))
    pulses = []
    gaps = np.diff(onsets, prepend=-math.inf, append=math.inf)
    isolated = set(onsets[(gaps[:-1] >= ISOLATION_S) & (gaps[1:] >= ISOLATION_S)].tolist())
    gap = np.diff(onsets)
    shams = [
        (float(t + g / 2), int(StimulusKind.LEFT), math.nan)
        for t, g in zip(onsets[:-1], gap, strict=True)
        if g >= SHAM_GAP_S
    ]
    sham_times = {t for t, _, _ in shams}
    history = []  # every measured antennal pulse: turned or not, and what came before it
    for r in pulse_responses(times, x, y, tracked, sorted(given + shams)):
        if r.time in sham_times:
            pulses.append(_Pulse(r, math.nan, 1.0, sham=True))
            continue
        if r.kind in ANTENNAL:
            history.append((math.isfinite(r.turn_angle), pulse_history(onsets, r.time)))
        if r.time not in isolated:
            continue
        i = min(int(np.searchsorted(times, r.time)), len(times) - 1)
        ground = 1.0
        if arena is not None and np.isfinite([x[i], y[i]]).all():
            ground = float(arena.ground_scales(np.array([[x[i], y[i]]]))[0][0])
        pulses.append(_Pulse(r, r_of[r.time], ground))
    # the samples no pulse disturbs: UNDISTURBED_S after each is the response's and its aftermath,
    # and LEAD_S before it the measured motion already shows it
    disturbed = np.zeros(len(times), dtype=bool)
    for t in onsets:
        disturbed |= (times >= t - LEAD_S) & (times < t + UNDISTURBED_S)
    motion = motion_of(times, x, y, tracked)
    speed = motion.speed
    d = _neighbours(run, c)
    # touching another (a body length between centres) it may be climbing or climbed on: an
    # entanglement's stillness is no rest, its start no end of a walk
    known = tracked & np.isfinite(speed) & ~disturbed & (d.min(axis=1) >= TOUCHING_M)
    walking = motion.walking
    p = np.column_stack((x, y))
    ok = np.isfinite(p).all(axis=1)
    wall = np.full(len(p), math.inf)  # m to the nearest wall or rock (inf: not known)
    normal = np.full((len(p), 2), math.nan)
    if arena is not None:
        wall[ok] = arena.obstacle_distance(p[ok])
        normal[ok] = arena.obstacle_normal(p[ok])
    visits, near_s, walking_s = wall_visits(
        times, (x, y, tracked & ~disturbed), wall, normal, motion
    )
    group = _groups(model, d, wall)
    dt = np.diff(times, append=times[-1])
    both = known[:-1] & known[1:]
    rests_ended = both & ~walking[:-1] & walking[1:]
    walks_ended = both & walking[:-1] & ~walking[1:]
    met = [
        (m, o)
        for o in range(len(run.ids))
        if o != c
        for m in meetings(
            times, (x, y, tracked), (run.x[:, o], run.y[:, o], run.tracked[:, o]), motion
        )
    ]

    def alone_before(i: int) -> bool:  # no one else within reach: the antennae meet a first one
        return i > 0 and bool((d[i - 1] < ANTENNAL_REACH_M).sum() == 0)

    # a stop after any meeting is the meeting's outcome, not the end of a walking bout
    after_meeting = np.zeros(len(times), dtype=bool)
    for m, _ in met:
        after_meeting |= (times >= m.time) & (times <= m.time + MEETING_WINDOW_S)
    walks_ended &= ~after_meeting[1:]
    at_sample = {m: min(int(np.searchsorted(times, m.time)), len(times) - 1) for m, _ in met}
    met = [(m, o) for m, o in met if known[at_sample[m]] and alone_before(at_sample[m])]
    at = [at_sample[m] for m, _ in met]

    def stopped_apart(m: Meeting, o: int) -> bool:
        # still while touching the other is being blocked or climbed, as for the bouts: a stop
        # is stillness a body length or more apart (times sorted: the window is a slice)
        a = int(np.searchsorted(times, m.time, side="left"))
        b = int(np.searchsorted(times, m.time + MEETING_WINDOW_S, side="right"))
        return bool((~walking[a:b] & (d[a:b, o] >= TOUCHING_M)).any())

    free = known & walking & (d.min(axis=1) >= model.avoid_range)
    speed_scale, turn_scale = np.ones(len(times)), np.ones(len(times))
    if arena is not None:
        reach = model.body_length_max / 2 + model.antenna_reach + model.body_width
        clear = ok & (wall > reach)
        flat = np.zeros(len(p), dtype=bool)
        flat[ok] = np.hypot(*arena.terrain(p[ok])[1].T) < FLAT_GRADE
        free &= clear & flat
        speed_scale[ok], turn_scale[ok] = arena.ground_scales(p[ok])
    speeds = (speed / speed_scale)[free]

    def exposure(chosen: np.ndarray) -> np.ndarray:
        return np.bincount(group[chosen], dt[chosen], minlength=GROUPS)

    def ends(chosen: np.ndarray) -> np.ndarray:
        return np.bincount(group[:-1][chosen], minlength=GROUPS)

    return (
        pulses,
        history,
        _Undisturbed(
            exposure(known & ~walking),
            exposure(known & walking & ~after_meeting),  # an end there is the meeting's
            ends(rests_ended),
            ends(walks_ended),
            [stopped_apart(m, o) for m, o in met],
            [int(group[i]) for i in at],
            float(np.median(speeds)) if np.sum(dt[free]) >= FREE_WALK_S else math.nan,
            _turn_lags(
                times, run.heading[:, c] if run.heading is not None else None, free, turn_scale
            ),
            visits,
            (near_s, walking_s),
        ),
    )


def _turn_lags(
    times: np.ndarray, heading: np.ndarray | None, free: np.ndarray, scale: np.ndarray
) -> np.ndarray:
    """(len(TURN_LAGS_S), 3): for each lag, the sum of w_k w_k+L, its count and L (s); w is the
    heading's turn rate (rad/s, over the ground's turning scale ``scale``) from one state to the
    next (:func:`~swarm_experiment.metrics.last_at_each_time`), both free, and
    L the lag in whole steps of at least 2 nearest :data:`TURN_LAGS_S`, on an even time step."""
    out = np.zeros((len(TURN_LAGS_S), 3))
    if heading is None or len(times) < 2:
        return out
    last = last_at_each_time(times)
    t, h, ok, scale = times[last], heading[last], free[last], scale[last]
    if len(t) < 8:
        return out
    step = np.diff(t)
    dt = float(np.median(step))
    turned = np.mod(np.diff(h) + math.pi, 2 * math.pi) - math.pi
    w = turned / step / scale[:-1]
    even = np.abs(step - dt) < dt / 4
    ok = ok[:-1] & ok[1:] & np.isfinite(w) & even
    for row, lag_s in enumerate(TURN_LAGS_S):
        lag = max(2, round(lag_s / dt))
        if lag >= len(w):
            continue
        pair = ok[:-lag] & ok[lag:] & (np.abs(t[lag:-1] - t[: -lag - 1] - lag * dt) < dt / 4)
        out[row] = (float(np.sum((w[:-lag] * w[lag:])[pair])), float(pair.sum()), lag * dt)
    return out


def _not_determined(name: str, default: float, events: int, why: str) -> FittedValue:
    return FittedValue(name, None, default, math.nan, math.nan, events, why)


def _response_probability(model: InsectModel, pulses: Sequence[_Pulse]) -> FittedValue:
    name, default = "response_probability", model.response_probability
    felt = [
        p
        for p in pulses
        if not p.sham
        and p.response.kind in ANTENNAL
        and p.response.amplitude >= model.min_response_voltage
    ]
    shams = [p for p in pulses if p.sham]
    basis = (
        f"isolated antennal pulses of at least {model.min_response_voltage:g} V, habituation "
        "counted"
    )
    if len(felt) < MIN_EVENTS or len(shams) < MIN_EVENTS:
        return _not_determined(name, default, len(felt), f"{basis}; {len(shams)} sham onsets")
    turned = [math.isfinite(p.response.turn_angle) for p in felt]
    # one array: the pulses (turned, R, 0) and the sham onsets (turned, NaN, 1), resampled alike
    data = np.array(
        [(float(t), p.responsiveness, 0.0) for t, p in zip(turned, felt, strict=True)]
        + [(float(math.isfinite(p.response.turn_angle)), math.nan, 1.0) for p in shams]
    )

    def probability(d: np.ndarray) -> float:
        pulse, sham = d[d[:, 2] == 0], d[d[:, 2] == 1]
        if not len(pulse) or not len(sham):
            return math.nan
        f = float(sham[:, 0].mean())
        p = (pulse[:, 0].sum() - f * len(pulse)) / ((1 - f) * pulse[:, 1].sum())
        return float(np.clip(p, 0.001, 0.999))

    basis += f"; false turns {data[data[:, 2] == 1, 0].mean():.2f} at {len(shams)} sham onsets"
    value = probability(data)
    return FittedValue(name, value, default, *_bootstrap(data, probability), len(felt), basis)


def _table(model: InsectModel, pulses: Sequence[_Pulse]) -> list[FittedValue]:
    shown = [
        p
        for p in pulses
        if not p.sham and p.response.kind in ANTENNAL and math.isfinite(p.response.turn_angle)
    ]
    out = []
    for measure, rows in TABLE_ROWS.items():
        ratios = []
        for p in shown:
            table = Response.at(model, p.response.amplitude)
            value = abs(getattr(p.response, measure))
            expected = {
                "turn_angle": table.turn_angle,
                "turn_rate": table.turn_rate,
                "run_distance": table.run_distance * p.ground,
                "run_speed": table.run_speed * p.ground,
            }[measure]
            if math.isfinite(value) and expected > 0:
                ratios.append(value / expected)
        basis = f"responses to antennal pulses: measured {measure} over the table's"
        r = np.array(ratios)
        for row in rows:
            default = float(getattr(model, row))
            if len(r) < MIN_EVENTS:
                out.append(_not_determined(row, default, len(r), basis))
                continue
            scale = float(np.median(r))
            low, high = _bootstrap(r, lambda d: float(np.median(d)))
            out.append(
                FittedValue(
                    row, default * scale, default, default * low, default * high, len(r), basis
                )
            )
    return out


BOUT_VALUES = ("rest_bout_mean", "walk_bout_mean", "neighbour_rest_gain", "shelter_rest_factor")


def _hessian(f: Callable[[np.ndarray], float], x: np.ndarray, h: float = 1e-4) -> np.ndarray:
    """The central-difference Hessian of ``f`` at ``x``."""
    k = len(x)
    out = np.zeros((k, k))
    for i in range(k):
        for j in range(k):
            e_i, e_j = np.eye(k)[i] * h, np.eye(k)[j] * h
            out[i, j] = (
                f(x + e_i + e_j) - f(x + e_i - e_j) - f(x - e_i + e_j) + f(x - e_i - e_j)
            ) / (4 * h * h)
    return out


def _bouts(
    model: InsectModel, parts: Sequence[_Undisturbed], sheltering: bool
) -> list[FittedValue]:
    """The bout hazards' joint maximum likelihood over the groups: the rest and walk means, and
    the neighbours' gain and the shelter's factor where enough bouts end among neighbours and in
    shelter (``sheltering``: the arena is known); the others stay at the default. Intervals from
    the likelihood's curvature, on the log scale."""
    e_rest, e_walk, k_rest, k_walk = (
        np.sum([getattr(p, field) for p in parts], axis=0) if parts else np.zeros(GROUPS)
        for field in ("rest_exposure", "walk_exposure", "rests_ended", "walks_ended")
    )
    group = np.arange(GROUPS)
    ends = k_rest + k_walk
    events = {
        "rest_bout_mean": int(k_rest.sum()),
        "walk_bout_mean": int(k_walk.sum()),
        "neighbour_rest_gain": int(ends[group >= 2].sum()),
        "shelter_rest_factor": int(ends[group % 2 == 1].sum()) if sheltering else 0,
    }
    default = np.array([float(getattr(model, n)) for n in BOUT_VALUES])
    free = [k for k, n in enumerate(BOUT_VALUES) if events[n] >= MIN_EVENTS and default[k] > 0]
    basis = "bouts no pulse disturbs: the model's hazards by neighbours and shelter, jointly"
    if not free:
        return [_not_determined(n, default[k], events[n], basis) for k, n in enumerate(BOUT_VALUES)]

    def values(x: np.ndarray) -> np.ndarray:
        v = default.copy()
        v[free] = np.exp(x)
        return v

    def nll(x: np.ndarray) -> float:
        rest, walk, gain, shelter = values(x)
        f = _bout_factor(gain, shelter)
        rest_rate, walk_rate = 1.0 / (rest * f), f / walk
        return float(
            np.sum(rest_rate * e_rest - k_rest * np.log(rest_rate))
            + np.sum(walk_rate * e_walk - k_walk * np.log(walk_rate))
        )

    found = minimize(nll, np.log(default[free]), method="Nelder-Mead",
                     options={"xatol": 1e-6, "fatol": 1e-9, "maxiter": 4000})  # fmt: skip
    x = found.x
    try:
        spread = 1.96 * np.sqrt(np.diag(np.linalg.inv(_hessian(nll, x))))
    except np.linalg.LinAlgError:
        spread = np.full(len(x), math.nan)
    out = []
    for k, name in enumerate(BOUT_VALUES):
        if k not in free:
            out.append(_not_determined(name, default[k], events[name], basis))
            continue
        j = free.index(k)
        value = float(math.exp(x[j]))
        low, high = (float(math.exp(x[j] + sign * spread[j])) for sign in (-1, 1))
        out.append(FittedValue(name, value, default[k], low, high, events[name], basis))
    return out


def _stops(
    model: InsectModel, parts: Sequence[_Undisturbed], walk_bout_mean: float, factor_of: np.ndarray
) -> FittedValue:
    name, default = "contact_stop_probability", model.contact_stop_probability
    stopped = np.array([s for p in parts for s in p.meetings], dtype=float)
    factor = factor_of[np.array([g for p in parts for g in p.meeting_group], dtype=int)]
    basis = "meetings of walking insects no pulse disturbs, less a bout's chance of ending"
    if len(stopped) < MIN_EVENTS:
        return _not_determined(name, default, len(stopped), basis)
    data = np.column_stack((stopped, 1.0 - np.exp(-MEETING_WINDOW_S * factor / walk_bout_mean)))

    def share(d: np.ndarray) -> float:
        q = float(d[:, 1].mean())
        return float(np.clip((d[:, 0].mean() - q) / (1 - q), 0.0, 1.0))

    return FittedValue(name, share(data), default, *_bootstrap(data, share), len(stopped), basis)


def _walk_speeds(model: InsectModel, parts: Sequence[_Undisturbed]) -> list[FittedValue]:
    speeds = np.array([p.walk_speed for p in parts if math.isfinite(p.walk_speed)])
    basis = f"each insect's median speed over {FREE_WALK_S:g} s or more of free walking"
    if len(speeds) < MIN_EVENTS or np.any(speeds <= 0):
        return [
            _not_determined(n, getattr(model, n), len(speeds), basis)
            for n in ("walk_speed_median", "walk_speed_sigma")
        ]

    def median(d: np.ndarray) -> float:
        return float(np.median(d))

    def sigma(d: np.ndarray) -> float:
        q1, q3 = np.percentile(np.log(d), [25, 75])
        return float((q3 - q1) / 1.349)

    return [
        FittedValue(n, f(speeds), getattr(model, n), *_bootstrap(speeds, f), len(speeds), basis)
        for n, f in (("walk_speed_median", median), ("walk_speed_sigma", sigma))
    ]


def _turning(model: InsectModel, parts: Sequence[_Undisturbed]) -> list[FittedValue]:
    lags = np.array([p.turn_lags for p in parts if p.turn_lags[:, 1].min() >= TURN_PAIRS])
    basis = "the free turn rate's autocovariance at two lags (an Ornstein-Uhlenbeck rate)"
    names = ("turn_noise", "turn_tau")
    # the same lags (s) for every insect: one time step, up to the rounding of its stamps
    if len(lags) < MIN_EVENTS or not np.allclose(lags[:, :, 2], lags[0, :, 2], rtol=1e-6):
        return [_not_determined(n, getattr(model, n), len(lags), basis) for n in names]
    l1, l2 = lags[0, :, 2]

    def both(d: np.ndarray) -> tuple[float, float]:
        c1, c2 = (d[:, row, 0].sum() / d[:, row, 1].sum() for row in range(2))
        rho = c2 / c1 if c1 > 0 else math.nan
        if not 0 < rho < 1:
            return math.nan, math.nan
        tau = -(l2 - l1) / math.log(rho)
        return math.sqrt(c1 * math.exp(l1 / tau)), tau  # C(L) = turn_noise^2 exp(-L / tau)

    def component(k: int) -> Callable[[np.ndarray], float]:
        return lambda d: both(d)[k]

    values = both(lags)
    out = []
    for k, name in enumerate(names):
        if not math.isfinite(values[k]):
            out.append(_not_determined(name, getattr(model, name), len(lags), basis))
            continue
        low, high = _bootstrap(lags, component(k))
        out.append(FittedValue(name, values[k], getattr(model, name), low, high, len(lags), basis))
    return out


class Overlaps(NamedTuple):
    """The runs' episodes of bodies overlapping (the entanglements of Fig. 4b, as a batch counts
    them) and what came before each: a pulse, and whether both insects were walking."""

    episodes: int
    insect_hours: float  # h of insects tracked, over all runs with headings
    pulsed: Estimate  # share with either insect pulsed in the STIMULATED_WITHIN_S before
    both_walking: Estimate  # share with both walking MIN_EPISODE_S before it began
    runs_without_headings: int  # runs whose overlaps cannot be placed (no headings recorded)


def overlaps(runs: Sequence[RunData]) -> Overlaps:
    """The overlap episodes of ``runs`` and what preceded them."""
    pulsed, walking, hours, blind = [], [], 0.0, 0
    for run in runs:
        found = overlapping_episodes(run)
        if found is None:
            blind += 1
            continue
        held = np.diff(run.times, append=run.times[-1])[:, None]
        hours += float(np.sum(held * run.tracked)) / 3600.0
        column = {int(cid): c for c, cid in enumerate(run.ids)}
        moving = [
            motion_of(run.times, run.x[:, c], run.y[:, c], run.tracked[:, c]).walking
            for c in range(len(run.ids))
        ]
        for e in found:
            pulsed.append(float(any(e.stimulated)))
            i = int(np.searchsorted(run.times, e.start - MIN_EPISODE_S))
            if 0 < i < len(run.times):
                walking.append(float(all(moving[column[cid]][i] for cid in e.ids)))
    return Overlaps(len(pulsed), hours, estimate_of(pulsed), estimate_of(walking), blind)


class Walls(NamedTuple):
    """Undisturbed walking near walls and rocks, measured without the model (the arena known)."""

    visit: Estimate  # s a visit lasts
    along: Estimate  # share of a visit moving along the surface
    near_share: Estimate  # share of an insect's walking time near them, over the insects


def walls(parts: Sequence[_Undisturbed]) -> Walls:
    """The visits and walking times of ``parts`` (each insect's), estimated."""
    visits = [v for p in parts for v in p.wall_visits]
    shares = [near / total for near, total in (p.walking_near_walls for p in parts) if total > 0]
    return Walls(
        estimate_of([v.duration for v in visits]),
        estimate_of([v.along for v in visits]),
        estimate_of(shares),
    )


class Fit(NamedTuple):
    """The fitted values and the events the figures show."""

    values: list[FittedValue]
    responses: list[tuple[float, bool, float]]  # isolated antennal pulses: (V, turned, R(H))
    bouts: list[Bout]  # every complete walking and resting bout
    pulses: int  # acknowledged pulses in the runs
    # measured antennal pulses' turned share by recent pulses and by rest (insect_measures)
    habituation: dict[str, dict[str, Estimate]]
    overlaps: Overlaps
    walls: Walls


def fit_runs(runs: Sequence[RunData], default: InsectModel, arena: Arena | None = None) -> Fit:
    """Every parameter this module estimates, over all the cyborgs of ``runs`` (one lab's
    recordings, on ``arena`` when it is known: its walls and ground), the others at
    ``default``."""
    pulses: list[_Pulse] = []
    history: list[tuple[bool, PulseHistory]] = []
    parts: list[_Undisturbed] = []
    found: list[Bout] = []
    for run in runs:
        for c in range(len(run.ids)):
            got, before, part = _cyborg(default, arena, run, c)
            pulses += got
            history += before
            parts.append(part)
            found += bouts(run.times, run.x[:, c], run.y[:, c], run.tracked[:, c])
    fitted_bouts = _bouts(default, parts, arena is not None)
    bout = {b.name: b.default if b.value is None else b.value for b in fitted_bouts}
    factor_of = _bout_factor(bout["neighbour_rest_gain"], bout["shelter_rest_factor"])
    values = [
        _response_probability(default, pulses),
        *_table(default, pulses),
        *fitted_bouts,
        _stops(default, parts, bout["walk_bout_mean"], factor_of),
        *_walk_speeds(default, parts),
        *_turning(default, parts),
    ]
    responses = [
        (p.response.amplitude, math.isfinite(p.response.turn_angle), p.responsiveness)
        for p in pulses
        if not p.sham and p.response.kind in ANTENNAL
    ]
    turned = habituation([h[0] for h in history], [h[1] for h in history])
    pulses_applied = sum(len(r.applied) for r in runs)
    return Fit(values, responses, found, pulses_applied, turned, overlaps(runs), walls(parts))
