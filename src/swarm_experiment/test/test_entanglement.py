"""Entanglement counted both ways the paper shows it: markers under 6 cm and bodies overlapping,
from recorded poses alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarm_experiment.entanglement import (
    BODY_LENGTH_M,
    BODY_WIDTH_M,
    MIN_EPISODE_S,
    capsules_overlap,
    close_episodes,
    overlap_episodes,
)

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
    episodes = close_episodes(*passes((0.05, 5.0, 2.0), (0.07, 20.0, 5.0), (0.05, 40.0, 3.0)), [])
    assert [(round(e.start, 2), e.ids) for e in episodes] == [(5.0, (4, 7)), (40.0, (4, 7))]
    assert abs(episodes[1].end - episodes[1].start - (3.0 - 1 / RATE)) < 1e-9  # the last state


def test_a_brush_shorter_than_the_minimum_is_no_entanglement():
    assert close_episodes(*passes((0.03, 5.0, MIN_EPISODE_S / 2)), []) == []
    assert len(close_episodes(*passes((0.03, 5.0, MIN_EPISODE_S + 0.1)), [])) == 1


def test_an_episode_under_way_at_the_end_counts():
    assert len(close_episodes(*passes((0.04, 58.0, 10.0)), [])) == 1


def test_a_marker_lost_ends_an_episode_nothing_is_known_of_it():
    times, x, y, tracked, ids = passes((0.04, 5.0, 4.0))
    tracked[(times >= 6.5) & (times < 7.0), 1] = False  # 7's marker lost mid-overlap
    episodes = close_episodes(times, x, y, tracked, ids, [])
    assert [round(e.start, 2) for e in episodes] == [5.0, 7.0]


def test_each_episode_says_which_cyborg_had_just_been_stimulated():
    run = passes((0.04, 10.0, 2.0), (0.04, 30.0, 2.0))
    pulses = [(8.0, 4), (29.5, 7), (1.0, 7)]  # 7's pulse at 1 s is long over by 10 s
    episodes = close_episodes(*run, pulses)
    assert [e.stimulated for e in episodes] == [(True, False), (False, True)]


def test_fewer_than_two_cyborgs_have_no_episodes():
    times = np.arange(0.0, 5.0, 0.05)
    one = np.zeros((len(times), 1))
    assert close_episodes(times, one, one, one == 0, np.array([0]), []) == []


@pytest.mark.parametrize(
    ("offset", "heading_b", "overlapping"),
    [
        ((0.0, BODY_WIDTH_M), 0.0, False),  # side by side, touching
        ((0.0, BODY_WIDTH_M - 0.002), 0.0, False),  # pressed 2 mm: marker noise, not overlap
        ((0.0, BODY_WIDTH_M / 2), 0.0, True),  # one half on the other
        ((0.01, 0.0), 0.3, True),  # one on top of the other
        ((BODY_LENGTH_M, 0.0), 0.0, False),  # end to end, touching
        ((BODY_LENGTH_M - 0.01, 0.0), 0.0, True),  # head pushed 1 cm under the other's tail
        ((0.0, 0.0), math.pi / 2, True),  # crossed
        ((0.04, 0.04), math.pi / 2, False),  # a T apart
    ],
)
def test_capsules_overlap_when_one_body_reaches_into_the_other(offset, heading_b, overlapping):
    a = np.array([[1.0, 1.0]])
    result = capsules_overlap(a, np.zeros(1), a + offset, np.full(1, heading_b))
    assert result.tolist() == [overlapping]


def test_bodies_side_by_side_are_close_but_not_overlapping_one_on_another_is_both():
    times = np.arange(0.0, 10.0, 1 / RATE)
    k = len(times)
    x, y, heading = np.zeros((k, 2)), np.zeros((k, 2)), np.zeros((k, 2))
    y[:, 1] = BODY_WIDTH_M  # side by side the whole time: markers 3 cm apart
    on_top = (times >= 4.0) & (times < 6.0)
    y[on_top, 1] = 0.005
    heading[on_top, 1] = 0.4
    tracked, ids = np.ones((k, 2), bool), np.array([4, 7])
    close = close_episodes(times, x, y, tracked, ids, [])
    overlapping = overlap_episodes(times, x, y, heading, tracked, ids, [])
    assert [(e.start, round(e.end, 2)) for e in close] == [(0.0, round(times[-1], 2))]
    assert [(round(e.start, 2), round(e.end, 2)) for e in overlapping] == [(4.0, 5.95)]
