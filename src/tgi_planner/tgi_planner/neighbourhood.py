"""What the followers sense, and the sensing graph it makes.

Decentralised sensing on top of a central measurement: from the swarm state a follower keeps
only the tracked cyborgs j with 0 < |q_j - q_i| <= r (the paper's N_i for r = r_s, M_i for
r = r_free). Untracked cyborgs are left out: their positions are stale. Coincident cyborgs
(distance 0) are left out as in the paper's definition, so no rule divides by zero. The rounds
(:mod:`tgi_planner.tgi`, :mod:`tgi_planner.boids`) apply this over all followers at once; one
follower's neighbourhood, as the per-follower rules sensed it, is the test oracles'
(``cyborg_test_common.neighbourhood_reference``).
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi
# m: 1/d terms (TGI repulsion, BOIDS separation) use at least this distance. Two insects' centres
# cannot be closer than about a centimetre, so this only keeps mocap noise or a bad pose from
# making a term infinite.
MIN_TERM_DISTANCE = 1e-3


def sensing_groups(positions: np.ndarray, tracked: np.ndarray, sensing_range: float) -> np.ndarray:
    """(n,) the group of each cyborg: the connected components of the sensing graph, whose edges
    join tracked cyborgs within ``sensing_range`` m of each other; -1 for an untracked cyborg.
    Groups are numbered 0, 1, ... in the order of their first member."""
    n = len(positions)
    labels = np.full(n, -1)
    seen = np.asarray(tracked, dtype=bool)
    near = np.hypot(*(positions[:, None, :] - positions[None, :, :]).transpose(2, 0, 1))
    near = (near <= sensing_range) & seen[:, None] & seen[None, :]
    group = 0
    for start in np.flatnonzero(seen):
        if labels[start] >= 0:
            continue
        frontier = [start]
        labels[start] = group
        while frontier:
            reached = np.flatnonzero(near[frontier].any(axis=0) & (labels < 0))
            labels[reached] = group
            frontier = list(reached)
        group += 1
    return labels
