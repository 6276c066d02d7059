"""Entanglement counted as the paper counts it: overlap episodes from positions alone."""

from __future__ import annotations

import numpy as np

from swarm_experiment.entanglement import MIN_OVERLAP_S, overlap_episodes

RATE = 20.0  # Hz of swarm states


def passes(*gaps: tuple[float, float, float]):
    """Two cyborgs (ids 4, 7): 7 sits still; 4 passes it ``gap`` m away, closest for ``held`` s
    from ``at`` s, else 0.5 m away. Returns times, x, y, tracked and ids."""
    times = np.arange(0.0, 60.0, 1 / RATE)
    x = np.zeros((len(times), 2))
    y = np.zeros((len(times), 2))
    x[:, 0] = 0.5
    for gap, at, held in gaps:
        near = (times >= at) & (times < at + held)
        x[near, 0] = gap
    return times, x, y, np.ones_like(x, dtype=bool), np.array([4, 7])


def test_two_passes_at_5_cm_count_twice_a_7_cm_pass_counts_none():
    episodes = overlap_episodes(*passes((0.05, 5.0, 2.0), (0.07, 20.0, 5.0), (0.05, 40.0, 3.0)), [])
    assert [(round(e.start, 2), e.ids) for e in episodes] == [(5.0, (4, 7)), (40.0, (4, 7))]
    assert abs(episodes[1].end - episodes[1].start - (3.0 - 1 / RATE)) < 1e-9  # the last state


def test_a_brush_shorter_than_the_minimum_is_no_entanglement():
    assert overlap_episodes(*passes((0.03, 5.0, MIN_OVERLAP_S / 2)), []) == []
    assert len(overlap_episodes(*passes((0.03, 5.0, MIN_OVERLAP_S + 0.1)), [])) == 1


def test_an_episode_under_way_at_the_end_counts():
    assert len(overlap_episodes(*passes((0.04, 58.0, 10.0)), [])) == 1


def test_a_marker_lost_ends_an_episode_nothing_is_known_of_it():
    times, x, y, tracked, ids = passes((0.04, 5.0, 4.0))
    tracked[(times >= 6.5) & (times < 7.0), 1] = False  # 7's marker lost mid-overlap
    episodes = overlap_episodes(times, x, y, tracked, ids, [])
    assert [round(e.start, 2) for e in episodes] == [5.0, 7.0]


def test_each_episode_says_which_cyborg_had_just_been_stimulated():
    run = passes((0.04, 10.0, 2.0), (0.04, 30.0, 2.0))
    pulses = [(8.0, 4), (29.5, 7), (1.0, 7)]  # 7's pulse at 1 s is long over by 10 s
    episodes = overlap_episodes(*run, pulses)
    assert [e.stimulated for e in episodes] == [(True, False), (False, True)]


def test_fewer_than_two_cyborgs_have_no_episodes():
    times = np.arange(0.0, 5.0, 0.05)
    one = np.zeros((len(times), 1))
    assert overlap_episodes(times, one, one, one == 0, np.array([0]), []) == []
