"""A frame of per-body poses as a round: one state a frame in phase, one a period out of phase,
and no pose skipped when a body's next pose comes before another's."""

from __future__ import annotations

import numpy as np

from mocap_bridge.pose_rounds import PoseRounds

ALL = np.ones(3, dtype=bool)


def states_of(order: list[int], tracked: np.ndarray = ALL) -> list[tuple[str, int]]:
    """Feed the bodies' poses in ``order``; where each state fell due: ("before", k) when due
    before pose k entered, ("after", k) once pose k was taken."""
    rounds, due = PoseRounds(len(tracked)), []
    for k, row in enumerate(order):
        if rounds.before(row):
            due.append(("before", k))
        if rounds.after(row, tracked):
            due.append(("after", k))
    return due


def test_bodies_reporting_once_a_period_give_one_state_at_the_last_report():
    # in phase or out of it, what counts is that each reports once: 3 periods of 3 bodies
    assert states_of([0, 1, 2, 2, 0, 1, 1, 2, 0]) == [("after", 2), ("after", 5), ("after", 8)]


def test_a_body_reporting_again_first_gives_the_rounds_state_before_its_pose_enters():
    # body 2's pose of a period is late: body 0's next comes first, so what the round had
    # (0 and 1) is a state before 0's new pose enters; 2's late pose then counts in the new round
    assert states_of([0, 1, 0, 2, 1]) == [("before", 2), ("after", 4)]


def test_an_untracked_body_is_not_waited_for():
    lost = np.array([True, True, False])
    assert states_of([0, 1, 0, 1], lost) == [("after", 1), ("after", 3)]
