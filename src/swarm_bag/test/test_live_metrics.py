"""swarm_bag's live metrics: the degree of autonomy so far and the closest pair (pure)."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_bag.live_metrics import UNKNOWN_DISTANCE, LiveMetrics


def test_autonomy_counts_overlapping_pulses_once_and_a_running_one_up_to_now():
    m = LiveMetrics([0, 1, 2], leader_id=0)
    m.state(10.0, np.zeros(3), np.arange(3.0), np.ones(3, bool))
    m.pulse(11.0, 0, 0.5)
    m.pulse(11.25, 0, 0.5)  # overlaps the first by 0.25 s: 0.75 s in all
    m.pulse(12.0, 1, 0.5)
    snap = m.snapshot(20.0)
    assert snap.autonomy_leader == pytest.approx(1 - 0.75 / 10)
    assert snap.autonomy == pytest.approx((1 - 0.075, 1 - 0.05, 1.0))
    assert snap.autonomy_followers == pytest.approx((0.95 + 1.0) / 2) and snap.pulses == 3
    # a pulse still running counts up to now only
    m.pulse(19.9, 2, 0.5)
    assert m.snapshot(20.0).autonomy[2] == pytest.approx(1 - 0.1 / 10)


def test_the_closest_pair_is_among_tracked_cyborgs_only():
    m = LiveMetrics([0, 1, 2], leader_id=0)
    x, y = np.array([0.0, 0.05, 1.0]), np.zeros(3)
    m.state(0.0, x, y, np.array([True, True, True]))
    assert m.snapshot(1.0).min_pair_distance == pytest.approx(0.05)
    m.state(1.0, x, y, np.array([True, False, True]))
    assert m.snapshot(1.0).min_pair_distance == pytest.approx(1.0)
    m.state(2.0, x, y, np.array([True, False, False]))
    assert m.snapshot(2.0).min_pair_distance == UNKNOWN_DISTANCE


def test_bad_pulses_and_unknown_cyborgs_are_ignored():
    m = LiveMetrics([0, 1], leader_id=0)
    m.state(0.0, np.zeros(2), np.arange(2.0), np.ones(2, bool))
    for cid, duration in ((7, 0.5), (1, float("nan")), (1, -1.0)):
        m.pulse(1.0, cid, duration)
    snap = m.snapshot(10.0)
    assert snap.pulses == 0 and snap.autonomy == (1.0, 1.0)
    assert all(np.isfinite(v) for v in (*snap.autonomy, snap.min_pair_distance))
