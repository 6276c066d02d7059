"""One follower's neighbourhood, as the per-follower TGI and BOIDS rules sensed it before the
rounds replaced them (:mod:`tgi_planner.neighbourhood` states the rule): the oracles'
(``tgi_reference``, ``boids_reference``) sensing, kept beside them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cyborg_common.swarm_state import SwarmArrays
from tgi_planner.neighbourhood import TWO_PI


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
