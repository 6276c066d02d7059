"""swarm_experiment's metrics on hand-made runs (pure)."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_experiment.arrival import arrived
from swarm_experiment.metrics import (
    GOAL_DISTANCES,
    IN_GOAL_AREA,
    MEASURES,
    RUN_KEYS,
    GoalShares,
    Metrics,
    RunData,
    arrived_by,
    autonomy,
    closest_pairs,
    compute_metrics,
    goal_points,
    goal_stretches,
    measure,
    path_of,
    time_to_gathered,
    within_key,
)
from swarm_experiment.records import AppliedPulse, GoalChange

GOAL = (3.0, 1.0, 0.4)


def run(applied=(), final_distances=(0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 0.05, 0.05, 0.05, 0.05)):
    """Ten cyborgs on a line toward the goal, reaching the given distances from it at t = 10 s."""
    times = np.linspace(0.0, 10.0, 11)
    final = np.asarray(final_distances)
    start = final + 2.0
    d = start[None, :] + (final - start)[None, :] * (times / 10.0)[:, None]
    n = len(final)
    return RunData(
        "tgi",
        1,
        np.arange(n),
        0,
        times,
        GOAL[0] - d,
        np.full((len(times), n), GOAL[1]),
        np.ones((len(times), n), dtype=bool),
        GOAL,
        [AppliedPulse(*a) for a in applied],
    )


def test_a_runs_metrics_are_the_fields_of_the_metrics_record_each_once():
    m = compute_metrics(run())
    assert list(m) == [*RUN_KEYS, *MEASURES]  # the tables' order
    assert sorted(m) == sorted(Metrics.__annotations__)
    assert [within_key(d) for d in GOAL_DISTANCES] == list(GoalShares.__annotations__)


def test_a_measure_is_read_by_name_and_a_run_key_is_no_measure():
    m = compute_metrics(run())
    assert measure(m, "pulses_total") == 0 and measure(m, "position_error_mean_m") is None
    with pytest.raises(KeyError, match="algorithm"):
        measure(m, "algorithm")


def test_the_arrival_curve_counts_the_swarm_within_each_distance_at_the_end():
    m = compute_metrics(run())
    assert [m[f"within_{d:.1f}m_fraction"] for d in (0.2, 0.4, 0.6, 0.8, 1.0)] == [
        0.5,
        0.6,
        0.7,
        0.8,
        0.9,
    ]
    assert m["arrived_fraction"] == 0.6  # the 0.4 m goal region


def test_gathered_is_the_first_time_90_percent_are_within_0_6_m():
    r = run(final_distances=(0.1,) * 9 + (5.0,))
    # distance 2.1 - 2 t / 10 for nine of ten: within 0.6 m from t = 7.5 s, first state at 8 s
    assert time_to_gathered(r) == pytest.approx(8.0)
    assert time_to_gathered(run(final_distances=(0.1,) * 8 + (5.0, 5.0))) is None
    assert (
        compute_metrics(run(final_distances=(0.1,) * 8 + (5.0, 5.0)))["time_to_gathered_s"] is None
    )


def test_autonomy_counts_overlapping_pulses_once():
    r = run(applied=[(1.0, 0, 0.5, 0), (1.25, 0, 0.5, 0), (9.8, 0, 0.5, 0)])
    # [1, 1.75] and [9.8, 10] (the run ends at 10 s): 0.95 s of 10 s
    assert autonomy(r, 0) == pytest.approx(1 - 0.95 / 10)
    assert autonomy(r, 1) == 1.0


def test_arrived_needs_the_leader_in_the_goal_region_and_90_percent_in_the_goal_area():
    leader = np.array([True] + [False] * 9)
    x = GOAL[0] - np.array([0.3] + [0.55] * 8 + [2.0])  # 9 of 10 within 0.6 m
    y = np.full(10, GOAL[1])
    assert arrived(x, y, GOAL, leader)
    assert not arrived(x - np.array([0.2] + [0.0] * 9), y, GOAL, leader)  # leader 0.5 m out
    assert not arrived(x - np.array([0.0] * 8 + [0.1, 0.0]), y, GOAL, leader)  # 8 of 10


def test_a_runs_metrics_say_it_arrived_when_the_leader_and_the_swarm_did():
    assert not arrived_by(compute_metrics(run()))  # 7 of 10 end in the goal area
    assert arrived_by(compute_metrics(run(final_distances=(0.1,) * 10)))
    late_leader = (3.0,) + (0.1,) * 9  # the leader never within the goal region
    assert not arrived_by(compute_metrics(run(final_distances=late_leader)))


def test_a_runs_paths_keep_its_first_state_each_period_and_its_last():
    whole = run(applied=[(1.0, 2, 0.5, 0)])
    path = path_of(whole, period=3.0)
    assert path.times.tolist() == [0.0, 3.0, 6.0, 9.0, 10.0]
    assert np.array_equal(path.x, whole.x[[0, 3, 6, 9, 10]]) and path.tracked.shape == (5, 10)
    assert path.applied == [] and path.events == [] and path.ids is whole.ids
    assert path_of(path, period=3.0).times.tolist() == path.times.tolist()  # once is enough


def test_the_leaders_approach_autonomy_ends_when_it_first_is_in_the_goal_region():
    # the leader (final distance 0.1 m) enters the 0.4 m region when 2.1 - 2 t / 10 <= 0.4: 8.5 s,
    # first state at 9 s; stimulated [1, 4] and [9.5, 10]
    r = run(applied=[(1.0, 0, 3.0, 0), (9.5, 0, 0.5, 0)])
    m = compute_metrics(r)
    assert m["leader_time_to_goal_s"] == 9.0
    assert m["autonomy_leader_approach"] == pytest.approx(1 - 3.0 / 9.0, abs=1e-4)
    assert m["autonomy_leader"] == pytest.approx(1 - 3.5 / 10.0, abs=1e-4)


def test_the_followers_approach_autonomy_is_over_the_leaders_approach():
    # follower 1 stimulated [2, 5] during the leader's approach (9 s) and [9.5, 10] after it
    r = run(applied=[(2.0, 1, 3.0, 0), (9.5, 1, 0.5, 0)])
    m = compute_metrics(r)
    assert m["autonomy_followers_approach"] == pytest.approx(1 - 3.0 / 9.0 / 9, abs=1e-4)
    assert m["autonomy_followers"] == pytest.approx(1 - 3.5 / 10.0 / 9, abs=1e-4)


def test_closest_pairs_name_the_two_nearest_cyborgs_at_each_state():
    r = run(final_distances=(0.1, 0.15, 1.0))
    distance, pair = closest_pairs(r)
    np.testing.assert_allclose(distance[-1], 0.05, atol=1e-9)
    assert pair[-1].tolist() == [0, 1]


def test_the_closest_pairs_share_under_6_cm_is_of_the_trials_time():
    r = run(final_distances=(0.1, 0.15, 1.0))  # 0 and 1 are 5 cm apart throughout
    assert compute_metrics(r)["closest_pair_close_share"] == 1.0
    r.x[:, 1] -= 0.05  # 10 cm apart, except from the 6th of the 10 intervals on
    r.x[6:, 1] += 0.05
    assert compute_metrics(r)["closest_pair_close_share"] == pytest.approx(0.4)
    r.tracked[:, 2:] = r.tracked[:, 1:2] = False  # never two tracked
    assert compute_metrics(r)["closest_pair_close_share"] is None


def test_overlapping_bodies_are_counted_only_where_the_headings_were_recorded():
    r = run(final_distances=(0.1, 0.11, 1.0))  # 1 cm apart, same heading: one on the other
    assert compute_metrics(r)["entanglements_overlapping"] is None  # no headings
    r.heading = np.zeros_like(r.x)
    m = compute_metrics(r)
    assert m["entanglements_overlapping"] == 1 and m["entanglements"] == 1
    r.heading[:, 1] = np.pi / 2  # side by side, crossed: still on one another
    assert compute_metrics(r)["entanglements_overlapping"] == 1


def test_sensing_groups_are_the_components_of_the_sensing_graph():
    from tgi_planner.neighbourhood import sensing_groups

    positions = np.array([[0, 0], [1.2, 0], [2.4, 0], [5, 0], [5.5, 0], [9, 9]], dtype=float)
    tracked = np.array([True, True, True, True, True, False])
    labels = sensing_groups(positions, tracked, 1.5)
    assert list(labels) == [0, 0, 0, 1, 1, -1]  # a chain is one group; untracked in none
    assert list(sensing_groups(positions, tracked, 1.0)) == [0, 1, 2, 3, 3, -1]


def test_a_split_is_measured_in_groups_time_and_the_leaders_share_at_the_end():
    times = np.arange(0.0, 10.5, 0.5)
    n = 10
    x = np.tile(np.arange(n) * 0.5, (len(times), 1))  # a chain 0.5 m apart: one group
    x[times >= 4.0, 6:] += 3.0  # from 4 s on, the last four are cut off 3.5 m behind
    data = RunData(
        "tgi", 1, np.arange(n), 0, times, x, np.zeros_like(x), np.ones_like(x, dtype=bool), GOAL
    )
    m = compute_metrics(data)
    assert m["time_split_s"] == pytest.approx(6.0)
    assert m["leader_group_fraction"] == pytest.approx(0.6)
    assert m["groups_mean"] == pytest.approx((8 * 1 + 13 * 2) / 21, abs=1e-3)


def test_peak_duty_is_the_most_stimulated_share_of_any_window():
    # pulses of 0.5 s: four in a burst from 2 s (2 s of 2.5), one alone at 8 s
    pulses = [
        (2.0, 3, 0.5, 0),
        (2.5, 3, 0.5, 0),
        (3.0, 3, 0.5, 0),
        (3.5, 3, 0.5, 0),
        (8.0, 3, 0.5, 0),
    ]
    m = compute_metrics(run(pulses))
    assert m["peak_duty_followers"] == pytest.approx(2.5 / 10.0)  # the whole burst and 8 s
    assert m["peak_duty_leader"] == 0.0
    from swarm_experiment.metrics import peak_duty

    assert peak_duty(run(pulses), 3, window=2.0) == pytest.approx(1.0)
    assert peak_duty(run(pulses), 3, window=1.0) == pytest.approx(1.0)
    assert peak_duty(run([(1.0, 3, 0.5, 0), (1.2, 3, 0.5, 0)]), 3, window=1.0) == pytest.approx(0.7)


def random_run(seed: int, n: int = 12, k: int = 300) -> RunData:
    """A random walk of ``n`` cyborgs on a 4 m field, a tenth of the poses untracked."""
    rng = np.random.default_rng(seed)
    x = np.clip(rng.uniform(0, 4, n) + np.cumsum(rng.normal(0, 0.05, (k, n)), axis=0), 0, 4)
    y = np.clip(rng.uniform(0, 4, n) + np.cumsum(rng.normal(0, 0.05, (k, n)), axis=0), 0, 4)
    tracked = rng.random((k, n)) > 0.1
    return RunData("tgi", seed, np.arange(n) + 10, 10, np.arange(k) * 0.01, x, y, tracked, GOAL)


@pytest.mark.parametrize("seed", range(5))
def test_all_states_at_once_give_each_states_groups_and_closest_pair(seed):
    from scipy.spatial.distance import pdist

    from swarm_experiment.metrics import SPLIT_RANGE_M, group_counts
    from tgi_planner.neighbourhood import sensing_groups

    r = random_run(seed)
    counts = group_counts(r, chunk=64)
    distance, pair = closest_pairs(r)
    for k in range(len(r.times)):
        labels = sensing_groups(np.column_stack((r.x[k], r.y[k])), r.tracked[k], SPLIT_RANGE_M)
        assert counts[k] == labels.max() + 1
        seen = np.flatnonzero(r.tracked[k])
        d = pdist(np.column_stack((r.x[k, seen], r.y[k, seen])))
        a, b = np.triu_indices(len(seen), 1)
        j = int(np.argmin(d))
        assert distance[k] == pytest.approx(d[j], rel=1e-12)
        assert list(pair[k]) == list(r.ids[seen[[a[j], b[j]]]])


def moving_goal_run(changes) -> RunData:
    """Ten cyborgs walking along y = 1 m from x = 0 to 2 m over 0-5 s, resting, then on to 3 m
    over 6-10 s (the leader first), with the goal changes ``changes``."""
    times = np.linspace(0.0, 10.0, 101)
    front = np.interp(times, [0.0, 5.0, 6.0, 10.0], [0.0, 2.0, 2.0, 3.0])
    x = front[:, None] - np.linspace(0.0, 0.3, 10)[None, :]
    y = np.ones_like(x)
    start = (2.0, 1.0, 0.4)
    return RunData(
        "tgi", 1, np.arange(10), 0, times, x, y, np.ones_like(x, bool), start,
        goal_changes=[GoalChange(*c) for c in changes],
    )  # fmt: skip


def test_each_stretch_of_a_run_is_judged_against_the_goal_in_force_then():
    still = compute_metrics(moving_goal_run([]))  # the goal at 2 m all along: reached by 5 s
    assert still["leader_time_to_goal_s"] == pytest.approx(4.0)  # within 0.4 m at 1.6 m
    # moved to 3 m at 7 s: the arrival is the leader's at 3 m (2.6 m, at 8.4 s), and the end is
    # judged against 3 m: where the swarm is at 10 s, all of it within 0.6 m of 3 m
    moved = moving_goal_run([(7.0, 3.0, 1.0)])
    m = compute_metrics(moved)
    assert m["goal_region_m"] == [3.0, 1.0, 0.4]
    assert m["leader_time_to_goal_s"] == pytest.approx(8.4)
    assert m["arrived_fraction"] == 1.0 and m[IN_GOAL_AREA] == 1.0
    # nine of ten within 0.6 m of 3 m (the ninth, 0.27 m behind the front, at 2.4 m), not at 2 m
    assert m["time_to_gathered_s"] == pytest.approx(8.7)
    stretches = goal_stretches(moved)
    assert [(s.start_s, s.goal) for s in stretches] == [(0.0, (2.0, 1.0)), (7.0, (3.0, 1.0))]
    assert stretches[0].leader_reached_s == pytest.approx(4.0)
    assert stretches[1].leader_reached_s == pytest.approx(8.4)
    # moved where the swarm never went: it did not arrive, though it had at the first goal
    away = compute_metrics(moving_goal_run([(7.0, 0.5, 3.0)]))
    assert away["leader_time_to_goal_s"] is None and away["time_to_gathered_s"] is None
    assert not arrived_by(away) and arrived_by(m)
    # the state-by-state goal: the start's before the change, the new one from it on
    points = goal_points(moved)
    assert (points[moved.times < 7.0] == (2.0, 1.0)).all()
    assert (points[moved.times >= 7.0] == (3.0, 1.0)).all()
