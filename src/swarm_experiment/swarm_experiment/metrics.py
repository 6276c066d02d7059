"""The metrics of one run, from plain arrays (pure): the same function serves a bag's report and
a headless batch trial, so sim, real and batch runs are measured alike.

Degree of autonomy (the paper's definition): for each cyborg, the share of the run without
stimulation, stimulation being the union of the applied pulses' intervals [t, t + duration].
The tracker is calibrated on the leader's, over the whole run as the paper defines it.
``autonomy_leader_approach`` is the leader's over its approach only (from the start until it
first is in the goal region, or the whole run if it never is), reported beside it;
``autonomy_followers_approach`` the followers' over the same span, where the rules that call
followers in once the leader is there (gather) are compared with paper TGI on equal time.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import NamedTuple, TypedDict, cast

import numpy as np

from backpack_radio.driver import DEFAULTS as RADIO_DEFAULTS
from cyborg_common.contract import GOAL_AREA_RADIUS, ArenaEventKind
from tgi_planner.factory import FOLLOWER_DEFAULTS
from tgi_planner.neighbourhood import sensing_groups

from .arrival import enough_in_area, in_goal
from .entanglement import (
    CLOSE_DISTANCE_M,
    Episode,
    close_episodes,
    overlap_episodes,
    pair_distances,
)
from .records import AppliedPulse, GoalChange, OnboardEstimate, RecordedEvent

SPLIT_RANGE_M = float(FOLLOWER_DEFAULTS.load()["tgi.sensing_range"])
"""m: two cyborgs this close are in one group of the sensing graph (TGI's sensing range, for
every algorithm, so a split means the same whatever ran)."""
DUTY_WINDOW_S = float(RADIO_DEFAULTS.load()["safety.duty_window"])
"""s: the window of the radio's duty-cycle limit, over which the peak duty is measured."""
GOAL_DISTANCES = (0.2, 0.4, 0.6, 0.8, 1.0)  # m from the goal point: the arrival curve's steps


def within_key(distance: float) -> str:
    """The metric key of the share of the swarm within ``distance`` m of the goal at the end."""
    return f"within_{distance:.1f}m_fraction"


IN_GOAL_AREA = within_key(GOAL_AREA_RADIUS)  # the share in the goal area at the end


class SplitMeasures(TypedDict):
    """How the swarm split: the sensing graph's groups over the run."""

    groups_mean: float  # groups of the sensing graph, on average over the states
    time_split_s: float  # s with more than one group
    leader_group_fraction: float | None  # share of the swarm in the leader's group at the end


class OnboardMeasures(TypedDict):
    """With onboard sensing, how well the localisers did (all None in a mocap run)."""

    position_error_mean_m: float | None  # the onboard estimates' error while tracked
    position_error_p95_m: float | None
    onboard_tracked: float | None  # share of the estimates flagged tracked


GoalShares = TypedDict(
    "GoalShares",
    {
        "within_0.2m_fraction": float,
        "within_0.4m_fraction": float,
        "within_0.6m_fraction": float,
        "within_0.8m_fraction": float,
        "within_1.0m_fraction": float,
    },
)
"""The share of the swarm within each of :data:`GOAL_DISTANCES` of the goal point at the end."""


class RunKeys(TypedDict):
    """What a run is."""

    algorithm: str
    seed: int | None
    cyborgs: int
    goal_region_m: list[float]  # [x m, y m, radius m] of the goal in force at the end


class ControlMeasures(TypedDict):
    """How much the cyborgs were stimulated: the degree of autonomy and the pulses."""

    duration_s: float
    autonomy_leader: float
    autonomy_leader_approach: float  # until the leader first was in the goal region
    autonomy_followers: float | None  # None without followers
    autonomy_followers_approach: float | None  # until the leader first was in the goal region
    stimulated_fraction_followers: float | None  # 1 - autonomy, as the paper compares it
    stimulated_fraction_leader: float
    stimulated_time_followers_s: float | None
    peak_duty_leader: float  # the most stimulated share of any duty window
    peak_duty_followers: float | None
    pulses_total: int


class SafetyMeasures(TypedDict):
    """Entanglements both ways the paper shows them, and the simulator's climbing events."""

    entanglements: int  # markers under 6 cm for a second (Fig. 4d)
    entanglements_stimulated: int  # of them, with a cyborg stimulated at the start
    entanglements_overlapping: int | None  # bodies overlapping for a second (Fig. 4b)
    closest_pair_close_share: float | None  # share of the trial the closest pair is under 6 cm
    climbing_events: int


class ArrivalMeasures(GoalShares):
    """Where the swarm ended and when it got there."""

    arrived_fraction: float  # share in the goal region at the end
    time_to_gathered_s: float | None
    leader_time_to_goal_s: float | None


class Metrics(
    RunKeys, ControlMeasures, SafetyMeasures, ArrivalMeasures, SplitMeasures, OnboardMeasures
):
    """One run's metrics (:func:`compute_metrics`), as a bag's report and a batch's summary.json
    hold them."""

    min_pair_distance_m: float
    overturns: int
    mocap_loss_s: float  # s, the swarm's untracked time per cyborg


RUN_KEYS = tuple(RunKeys.__annotations__)
"""What a run is: the keys of :func:`compute_metrics` that name it."""
ONBOARD_MEASURES = tuple(OnboardMeasures.__annotations__)
MEASURES = (
    *ControlMeasures.__annotations__,
    *SafetyMeasures.__annotations__,
    "arrived_fraction",
    *GoalShares.__annotations__,
    "time_to_gathered_s",
    "leader_time_to_goal_s",
    "min_pair_distance_m",
    *SplitMeasures.__annotations__,
    "overturns",
    "mocap_loss_s",
    *ONBOARD_MEASURES,
)
"""What was measured of it: the other keys, in the order the tables show them."""
NO_ESTIMATES: OnboardMeasures = {
    "position_error_mean_m": None,
    "position_error_p95_m": None,
    "onboard_tracked": None,
}


@dataclass
class Estimates:
    """The onboard localisers' estimates of a run, against the truth."""

    times: np.ndarray  # (k,) s, onboard state stamps
    error: np.ndarray  # (k, n) m, distance of each estimate from the true position
    tracked: np.ndarray  # (k, n) bool, the estimate's own tracked flag

    @classmethod
    def of(cls, records: list[OnboardEstimate]) -> Estimates | None:
        """From the onboard states' records; None for none (a mocap run)."""
        if not records:
            return None
        times, errors, tracked = zip(*records, strict=True)
        return cls(np.array(times), np.array(errors), np.array(tracked, dtype=bool))

    def summary(self) -> OnboardMeasures:
        """Mean and 95th percentile of the error (m) of the estimates flagged tracked, and the
        share of them that were."""
        err = self.error[self.tracked]
        if not err.size:
            return NO_ESTIMATES | {"onboard_tracked": 0.0}
        return {
            "position_error_mean_m": round(float(np.mean(err)), 4),
            "position_error_p95_m": round(float(np.percentile(err, 95)), 4),
            "onboard_tracked": round(float(np.mean(self.tracked)), 4),
        }


@dataclass
class RunData:
    """What a run's metrics are computed from (a bag's or a headless trial's)."""

    algorithm: str
    seed: int | None
    ids: np.ndarray  # (n,) cyborg ids
    leader_id: int
    times: np.ndarray  # (k,) s, swarm state stamps
    x: np.ndarray  # (k, n) m
    y: np.ndarray  # (k, n) m
    tracked: np.ndarray  # (k, n) bool
    goal: tuple[float, float, float]  # x m, y m, radius m: the goal region at the start
    applied: list[AppliedPulse] = field(default_factory=list)
    events: list[RecordedEvent] = field(default_factory=list)
    estimates: Estimates | None = None  # the onboard localisers', with onboard sensing
    # whether /radio/status ever had a backpack's link up (None: no radio status recorded)
    radio_linked: bool | None = None
    # the goals the leader took after the start, in time order (same radius): each stretch of
    # the run is judged against the goal in force then
    goal_changes: list[GoalChange] = field(default_factory=list)
    heading: np.ndarray | None = None  # (k, n) rad, each state's headings (None: not recorded)

    @property
    def duration(self) -> float:
        """s from the first swarm state to the last."""
        return float(self.times[-1] - self.times[0]) if len(self.times) > 1 else 0.0


def states_at(run: RunData, keep: np.ndarray) -> RunData:
    """The run with only the states ``keep`` selects (indices or a mask over its times); its
    pulses, events and estimates as they are."""
    return replace(
        run,
        times=run.times[keep],
        x=run.x[keep],
        y=run.y[keep],
        tracked=run.tracked[keep],
        heading=None if run.heading is None else run.heading[keep],
    )


def last_at_each_time(times: np.ndarray) -> np.ndarray:
    """(m,) bool over sorted ``times``: the last sample at each distinct time (a bridge stamps a
    physics step's mocap frames alike, so a run can hold several states at one time)."""
    return np.append(times[1:] != times[:-1], True) if len(times) else np.zeros(0, dtype=bool)


def stimulated_spans(run: RunData, cyborg_id: int) -> list[tuple[float, float]]:
    """The union of the cyborg's pulse intervals (s), disjoint and in order."""
    merged: list[tuple[float, float]] = []
    for a, b in sorted(
        (p.time, p.time + p.duration) for p in run.applied if p.cyborg_id == cyborg_id
    ):
        if merged and a <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], b))
        else:
            merged.append((a, b))
    return merged


def peak_duty(run: RunData, cyborg_id: int, window: float = DUTY_WINDOW_S) -> float:
    """The largest share of any ``window`` s the cyborg was stimulated (what the radio's
    ``safety.duty_limit`` bounds): the stimulated time in the window ending at each span's end,
    where the maximum lies."""
    spans = stimulated_spans(run, cyborg_id)
    if not spans:
        return 0.0
    starts, ends = (np.array(v) for v in zip(*spans, strict=True))
    done = np.concatenate(([0.0], np.cumsum(ends - starts)))  # stimulated before span k

    def stimulated_until(t: np.ndarray) -> np.ndarray:
        k = np.searchsorted(starts, t, side="right") - 1
        inside = np.clip(t - starts[np.maximum(k, 0)], 0.0, (ends - starts)[np.maximum(k, 0)])
        return np.where(k >= 0, done[np.maximum(k, 0)] + inside, 0.0)

    return float(np.max(stimulated_until(ends) - stimulated_until(ends - window)) / window)


def stimulated_time(run: RunData, cyborg_id: int, until: float | None = None) -> float:
    """S of the run (up to ``until`` s, if given) covered by the union of the cyborg's pulses."""
    t0, t1 = run.times[0], run.times[-1] if until is None else until
    return float(
        sum(max(0.0, min(b, t1) - max(a, t0)) for a, b in stimulated_spans(run, cyborg_id))
    )


def autonomy(run: RunData, cyborg_id: int, until: float | None = None) -> float:
    """The degree of autonomy of one cyborg: the share of the run (up to ``until`` s, if given)
    without stimulation."""
    span = run.duration if until is None else until - float(run.times[0])
    return 1.0 - stimulated_time(run, cyborg_id, until) / span if span > 0 else 1.0


def closest_pairs(run: RunData) -> tuple[np.ndarray, np.ndarray]:
    """At each state, the smallest distance between two tracked cyborgs ((k,) m, inf if fewer
    than 2) and their ids ((k, 2), -1 then)."""
    a, b, d = pair_distances(run.x, run.y, run.tracked)
    if not d.shape[1]:
        return np.full(len(run.times), np.inf), np.full((len(run.times), 2), -1)
    j = np.argmin(d, axis=1)
    distance = d[np.arange(len(d)), j]
    pair = np.where(
        np.isfinite(distance)[:, None], np.column_stack((run.ids[a[j]], run.ids[b[j]])), -1
    )
    return distance, pair


def group_counts(run: RunData, chunk: int = 2000) -> np.ndarray:
    """(k,) the number of groups of the sensing graph at each state (untracked cyborgs in none):
    each cyborg takes the lowest column of its group by propagating labels along the graph's
    edges, and a group is counted at its lowest column (the same groups as
    ``neighbourhood.sensing_groups``, all states at once)."""
    n = len(run.ids)
    cols = np.arange(n)
    counts = np.zeros(len(run.times), dtype=int)
    for start in range(0, len(run.times), chunk):
        x, y, seen = (v[start : start + chunk] for v in (run.x, run.y, run.tracked))
        near = np.hypot(x[:, :, None] - x[:, None, :], y[:, :, None] - y[:, None, :])
        edge = (near <= SPLIT_RANGE_M) & seen[:, :, None] & seen[:, None, :]
        labels = np.where(seen, cols, n)
        while True:
            spread = np.where(edge, labels[:, None, :], n).min(axis=2)
            spread = np.where(seen, np.minimum(spread, labels), n)
            if np.array_equal(spread, labels):
                break
            labels = spread
        counts[start : start + chunk] = np.sum(labels == cols, axis=1)
    return counts


def final_groups(run: RunData) -> np.ndarray:
    """(n,) each cyborg's group of the sensing graph in the last state (-1: untracked)."""
    return sensing_groups(np.column_stack((run.x[-1], run.y[-1])), run.tracked[-1], SPLIT_RANGE_M)


def split_measures(run: RunData) -> SplitMeasures:
    """The mean number of groups, the time (s) with more than one, and the share of the swarm in
    the leader's group at the end (None if the leader is untracked then)."""
    count = group_counts(run)
    split_s = float(np.sum((count[:-1] > 1) * np.diff(run.times)))
    final = final_groups(run)
    leader = final[[int(i) for i in run.ids].index(run.leader_id)]
    share = None if leader < 0 else round(float(np.mean(final == leader)), 4)
    return {
        "groups_mean": round(float(np.mean(count)), 3),
        "time_split_s": round(split_s, 3),
        "leader_group_fraction": share,
    }


def goal_points(run: RunData) -> np.ndarray:
    """(k, 2) m: the goal point in force at each state."""
    points = np.tile(np.asarray(run.goal[:2], dtype=float), (len(run.times), 1))
    for change in run.goal_changes:
        points[run.times >= change.time] = (change.x, change.y)
    return points


def final_goal(run: RunData) -> tuple[float, float, float]:
    """m: the goal region (x, y, radius) in force at the end of the run."""
    if not run.goal_changes:
        return run.goal
    last = run.goal_changes[-1]
    return (last.x, last.y, run.goal[2])


def goal_distances(run: RunData) -> np.ndarray:
    """(k, n) m: each cyborg's distance from the goal point in force at each state."""
    points = goal_points(run)
    return np.hypot(run.x - points[:, :1], run.y - points[:, 1:])


class GoalStretch(NamedTuple):
    """A stretch of a run under one goal, as the run did under it."""

    start_s: float  # s from the run's start, when the goal took effect (0: the start's goal)
    goal: tuple[float, float]  # m
    leader_reached_s: float | None  # s from the run's start: the leader first in its region
    gathered_s: float | None  # s from the run's start: 90 % first within 0.6 m of it


def goal_stretches(run: RunData) -> list[GoalStretch]:
    """Each goal of the run over the states it was in force (a goal taken before the first
    state, or after the last, has no stretch of its own)."""
    t0 = float(run.times[0])
    starts = [t0, *(c.time for c in run.goal_changes)]
    ends = [*starts[1:], np.inf]
    points = [run.goal[:2], *((c.x, c.y) for c in run.goal_changes)]
    leader_col = [int(i) for i in run.ids].index(run.leader_id)
    reach = leader_in_region(run, leader_col)
    gathered = enough_in_area(np.mean(goal_distances(run) <= GOAL_AREA_RADIUS, axis=1))
    out = []
    for start, end, point in zip(starts, ends, points, strict=True):
        under = (run.times >= start) & (run.times < end)
        if not under.any():
            continue

        def first(hit: np.ndarray, under: np.ndarray = under) -> float | None:
            k = np.flatnonzero(hit & under)
            return float(run.times[k[0]] - t0) if len(k) else None

        goal = (float(point[0]), float(point[1]))
        out.append(GoalStretch(max(0.0, start - t0), goal, first(reach), first(gathered)))
    return out


def leader_in_region(run: RunData, leader_col: int) -> np.ndarray:
    """(k,) bool: the leader tracked and in the region of the goal in force, at each state."""
    points = goal_points(run)
    inside = np.hypot(run.x[:, leader_col] - points[:, 0], run.y[:, leader_col] - points[:, 1])
    return run.tracked[:, leader_col] & (inside <= run.goal[2])


def under_final_goal(run: RunData) -> np.ndarray:
    """(k,) bool: the states under the goal in force at the end (all, when it never changed)."""
    if not run.goal_changes:
        return np.ones(len(run.times), dtype=bool)
    return run.times >= run.goal_changes[-1].time


def measure(metrics: Metrics, key: str) -> float | None:
    """A measure of a run by name (one of :data:`MEASURES`): a number, or None where the run
    has none (a time to an event that did not happen, onboard errors of a mocap run)."""
    value = metrics.get(key)
    if value is None or isinstance(value, (int, float)):
        return value
    raise KeyError(f"{key!r} is no measure of a run")


def goal_shares(run: RunData) -> GoalShares:
    """The share of the swarm within each of :data:`GOAL_DISTANCES` of the goal at the end."""
    final = goal_distances(run)[-1]
    shares = {within_key(d): round(float(np.mean(final <= d)), 4) for d in GOAL_DISTANCES}
    return cast(
        GoalShares, shares
    )  # its keys, one per distance (src/swarm_experiment/test/test_metrics.py)


def time_to_gathered(run: RunData) -> float | None:
    """S from the start until 90 % of the swarm first was within 0.6 m of the goal point in force
    at the end, under it (None if never)."""
    share = np.mean(goal_distances(run) <= GOAL_AREA_RADIUS, axis=1)
    hits = np.flatnonzero(enough_in_area(share) & under_final_goal(run))
    return float(run.times[hits[0]] - run.times[0]) if len(hits) else None


def _pulse_times(run: RunData) -> list[tuple[float, int]]:
    """(t s, cyborg id) of each applied pulse: what an episode's stimulated flags read."""
    return [(p.time, p.cyborg_id) for p in run.applied]


def entanglement_episodes(run: RunData) -> list[Episode]:
    """The run's entanglements as markers under 6 cm (:mod:`.entanglement`)."""
    return close_episodes(run.times, run.x, run.y, run.tracked, run.ids, _pulse_times(run))


def overlapping_episodes(run: RunData) -> list[Episode] | None:
    """The run's entanglements as bodies overlapping (:mod:`.entanglement`); None without the
    headings they are placed by."""
    if run.heading is None or run.heading.shape != run.x.shape:
        return None
    return overlap_episodes(
        run.times, run.x, run.y, run.heading, run.tracked, run.ids, _pulse_times(run)
    )


def closest_pair_close_share(run: RunData) -> float | None:
    """The share of the run's time (each state held until the next) in which the closest two
    tracked cyborgs' markers are under 6 cm (Fig. 4e); None when no state has two tracked."""
    closest = closest_pairs(run)[0][:-1]
    held = np.diff(run.times)
    known = np.isfinite(closest)
    if not held[known].sum() > 0:
        return None
    return float(held[known & (closest < CLOSE_DISTANCE_M)].sum() / held[known].sum())


PATH_PERIOD_S = 1.0  # s between the states a drawing of a trial's paths keeps (2-5 cm walked)


def path_of(run: RunData, period: float = PATH_PERIOD_S) -> RunData:
    """What a drawing of a run's paths and final positions needs: its first state in each
    ``period`` s and its last, no pulses or events."""
    if len(run.times) == 0:
        return replace(run, applied=[], events=[], estimates=None)
    bins = np.floor((run.times - run.times[0]) / period)
    keep = np.union1d(np.unique(bins, return_index=True)[1], [len(run.times) - 1])
    return replace(states_at(run, keep), applied=[], events=[], estimates=None)


def arrived_by(metrics: Metrics) -> bool:
    """Whether a run arrived by its metrics: the leader reached the goal region and enough of
    the swarm ended in the goal area."""
    share = measure(metrics, IN_GOAL_AREA)
    return metrics["leader_time_to_goal_s"] is not None and bool(
        share is not None and enough_in_area(share)
    )


def compute_metrics(run: RunData) -> Metrics:
    """Every metric of a run (the keys: swarm_experiment's README)."""
    if len(run.times) < 2:
        raise ValueError("a run needs at least two swarm states")
    ids = [int(i) for i in run.ids]
    followers = [i for i in ids if i != run.leader_id]
    leader_col = ids.index(run.leader_id)
    # the leader's arrival: in the region of the goal in force at the end, under it
    reached = np.flatnonzero(leader_in_region(run, leader_col) & under_final_goal(run))
    untracked_s = float(np.sum(~run.tracked[:-1] * np.diff(run.times)[:, None]))
    stim_followers = [stimulated_time(run, i) for i in followers]
    approach_end = float(run.times[reached[0]]) if len(reached) else None

    def followers_autonomy(until: float | None = None) -> float | None:
        """The followers' mean degree of autonomy up to ``until`` (s); None without followers."""
        return float(np.mean([autonomy(run, i, until) for i in followers])) if followers else None

    autonomy_followers = followers_autonomy()
    autonomy_followers_approach = followers_autonomy(approach_end)
    autonomy_leader = autonomy(run, run.leader_id)
    episodes = entanglement_episodes(run)
    overlapping = overlapping_episodes(run)
    close_share = closest_pair_close_share(run)
    return {
        "algorithm": run.algorithm,
        "seed": run.seed,
        "cyborgs": len(ids),
        "goal_region_m": [float(v) for v in final_goal(run)],
        "duration_s": round(run.duration, 3),
        "autonomy_leader": round(autonomy_leader, 4),
        "autonomy_leader_approach": round(autonomy(run, run.leader_id, approach_end), 4),
        "autonomy_followers": None if autonomy_followers is None else round(autonomy_followers, 4),
        "autonomy_followers_approach": None
        if autonomy_followers_approach is None
        else round(autonomy_followers_approach, 4),
        # per second of trial: the share stimulated (1 - autonomy), as the paper compares it
        "stimulated_fraction_followers": None
        if autonomy_followers is None
        else round(1.0 - autonomy_followers, 4),
        "stimulated_fraction_leader": round(1.0 - autonomy_leader, 4),
        "stimulated_time_followers_s": round(float(np.mean(stim_followers)), 3)
        if followers
        else None,
        "peak_duty_leader": round(peak_duty(run, run.leader_id), 4),
        "peak_duty_followers": round(max(peak_duty(run, i) for i in followers), 4)
        if followers
        else None,
        "pulses_total": len(run.applied),
        "entanglements": len(episodes),
        "entanglements_stimulated": sum(1 for e in episodes if any(e.stimulated)),
        "entanglements_overlapping": None if overlapping is None else len(overlapping),
        "closest_pair_close_share": None if close_share is None else round(close_share, 4),
        # the simulator's own climbing events (none in a real run): a diagnostic
        "climbing_events": sum(
            1 for e in run.events if e.kind == ArenaEventKind.ENTANGLEMENT_START
        ),
        "arrived_fraction": round(
            float(np.mean(in_goal(run.x[-1], run.y[-1], final_goal(run)))), 4
        ),
        **goal_shares(run),
        "time_to_gathered_s": None if (t90 := time_to_gathered(run)) is None else round(t90, 3),
        "leader_time_to_goal_s": round(float(run.times[reached[0]] - run.times[0]), 3)
        if len(reached)
        else None,
        "min_pair_distance_m": round(float(np.min(closest_pairs(run)[0])), 4),
        **split_measures(run),
        "overturns": sum(1 for e in run.events if e.kind == ArenaEventKind.OVERTURN),
        "mocap_loss_s": round(untracked_s, 3),
        **(run.estimates.summary() if run.estimates is not None else NO_ESTIMATES),
    }
