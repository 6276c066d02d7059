"""The paper's measures as a run goes, for watching it live (pure: numpy, no rclpy).

The degree of autonomy of each cyborg so far (the share of the time since the first swarm state
without stimulation, from the stimuli the base station acknowledged, as the report computes it
afterwards from the bag) and the smallest distance between two tracked cyborgs in the newest
state. :mod:`swarm_bag.live_view` publishes them on ``/swarm/live_metrics``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial.distance import pdist

from cyborg_common.config import Defaults

__all__ = ["LIVE_VIEW_DEFAULTS", "UNKNOWN_DISTANCE", "LiveMetrics", "MetricsSnapshot"]

LIVE_VIEW_DEFAULTS = Defaults("live_view.yaml", "live_view")  # the live view node's section

UNKNOWN_DISTANCE = -1.0  # m: fewer than two cyborgs tracked (no NaN in a message)


@dataclass(frozen=True)
class MetricsSnapshot:
    """The measures at one instant."""

    ids: tuple[int, ...]
    autonomy: tuple[float, ...]  # per cyborg, 0..1
    autonomy_leader: float
    autonomy_followers: float  # mean over the followers
    min_pair_distance: float  # m, or UNKNOWN_DISTANCE
    pulses: int  # acknowledged pulses so far


class LiveMetrics:
    """Accumulates acknowledged pulses and swarm states (times in s, one clock)."""

    def __init__(self, ids: Sequence[int], leader_id: int):
        self.ids = tuple(int(i) for i in ids)
        self.leader_id = int(leader_id)
        self.start: float | None = None  # s, first state
        self.min_pair_distance = UNKNOWN_DISTANCE
        self.pulses = 0
        self._stimulated = dict.fromkeys(self.ids, 0.0)  # s, union of the pulses so far
        self._covered_until = dict.fromkeys(self.ids, -np.inf)  # s, end of that union

    def pulse(self, t: float, cyborg_id: int, duration: float) -> None:
        """An acknowledged pulse train of ``duration`` s that started at ``t`` s (overlaps with
        the cyborg's earlier pulses count once)."""
        if cyborg_id not in self._stimulated or not np.isfinite(duration) or duration <= 0:
            return
        self.pulses += 1
        end = t + duration
        self._stimulated[cyborg_id] += max(0.0, end - max(t, self._covered_until[cyborg_id]))
        self._covered_until[cyborg_id] = max(end, self._covered_until[cyborg_id])

    def state(self, t: float, x: np.ndarray, y: np.ndarray, tracked: np.ndarray) -> None:
        """A swarm state at ``t`` s: positions (m) and which cyborgs are tracked."""
        if self.start is None:
            self.start = t
        seen = np.flatnonzero(tracked)
        self.min_pair_distance = (
            float(pdist(np.column_stack((x[seen], y[seen]))).min())
            if len(seen) >= 2
            else UNKNOWN_DISTANCE
        )

    def snapshot(self, now: float) -> MetricsSnapshot:
        """The measures at ``now`` s (a pulse still running counts up to ``now``)."""
        elapsed = now - self.start if self.start is not None else 0.0

        def autonomy(cid: int) -> float:
            if elapsed <= 0:
                return 1.0
            running = max(0.0, self._covered_until[cid] - now)
            return float(np.clip(1.0 - (self._stimulated[cid] - running) / elapsed, 0.0, 1.0))

        values = tuple(autonomy(cid) for cid in self.ids)
        followers = [a for cid, a in zip(self.ids, values, strict=True) if cid != self.leader_id]
        leader = values[self.ids.index(self.leader_id)] if self.leader_id in self.ids else 1.0
        return MetricsSnapshot(
            self.ids,
            values,
            leader,
            float(np.mean(followers)) if followers else 1.0,
            self.min_pair_distance,
            self.pulses,
        )
