"""What follower i senses: the cyborgs within its sensing range, relative to itself.

Decentralised sensing on top of a central measurement: from the swarm state a follower keeps
only the tracked cyborgs j with 0 < |q_j - q_i| <= r (the paper's N_i for r = r_s, M_i for
r = r_free). Untracked cyborgs are left out: their positions are stale. Coincident cyborgs
(distance 0) are left out as in the paper's definition, so no rule divides by zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cyborg_common.swarm_state import SwarmArrays

TWO_PI = 2.0 * math.pi
# m: 1/d terms (TGI repulsion, BOIDS separation) use at least this distance. Two insects' centres
# cannot be closer than about a centimetre, so this only keeps mocap noise or a bad pose from
# making a term infinite.
MIN_TERM_DISTANCE = 1e-3


@dataclass(frozen=True)
class Neighbourhood:
    """The cyborgs a follower senses, relative to it."""

    rows: np.ndarray  # indices of the neighbours in the swarm state's arrays
    ids: np.ndarray  # ids of the neighbours
    offsets: np.ndarray  # (k, 2) m, q_j - q_i
    distances: np.ndarray  # (k,) m
    is_leader: np.ndarray  # (k,) bool

    def __len__(self) -> int:
        return len(self.ids)

    def within(self, radius: float) -> Neighbourhood:
        """The neighbours within ``radius`` (m)."""
        return self.subset(self.distances <= radius)

    def subset(self, keep: np.ndarray) -> Neighbourhood:
        """The neighbours where ``keep`` is true."""
        return Neighbourhood(
            self.rows[keep],
            self.ids[keep],
            self.offsets[keep],
            self.distances[keep],
            self.is_leader[keep],
        )

    def relative_bearings(self, heading: float) -> np.ndarray:
        """Bearing of each neighbour from i, counter-clockwise from i's heading, in [0, 2 pi)."""
        absolute = np.arctan2(self.offsets[:, 1], self.offsets[:, 0])
        return np.mod(absolute - heading, TWO_PI)


def sense(state: SwarmArrays, index: int, sensing_range: float, leader_id: int) -> Neighbourhood:
    """Tracked cyborgs other than ``index`` with 0 < distance <= ``sensing_range`` (m)."""
    offsets = state.positions - state.positions[index]
    distances = np.hypot(offsets[:, 0], offsets[:, 1])
    keep = state.tracked & (distances > 0.0) & (distances <= sensing_range)
    keep[index] = False
    rows = np.flatnonzero(keep)
    return Neighbourhood(
        rows,
        state.id[rows].astype(int),
        offsets[rows],
        distances[rows],
        state.id[rows] == leader_id,
    )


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
