"""Entanglement as the paper shows it, from recorded poses alone (pure), two ways:

- :func:`close_episodes` (Fig. 4d): two cyborgs' markers closer than :data:`CLOSE_DISTANCE_M`
  for at least :data:`MIN_EPISODE_S`;
- :func:`overlap_episodes` (Fig. 4b): their bodies overlapping for as long, each body the
  capsule of a nominal cyborg (:data:`BODY_LENGTH_M` by :data:`BODY_WIDTH_M`) placed from its
  marker's position and heading.

The batch and the report of any bag (a real run's included) count both, so simulated and real
runs are scored alike; the simulator's own climbing events are a diagnostic beside them.

Why these values: the paper shows entangled cyborgs overlapping (Fig. 4b) and entanglement at
marker distances under 6 cm (Fig. 4d, 4e). Two insects walking past each other side by side
(bodies 3 cm wide) come that close only briefly; held for a second, ten control periods, the
closeness is contact, not a pass (the minimum time is our choice, stated here). Bodies touching
side by side do not overlap; one on another does: an overlap is a body reaching
:data:`OVERLAP_DEPTH_M` into the other, beyond a millimetre of marker noise (our choice).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "BODY_LENGTH_M",
    "BODY_WIDTH_M",
    "CLOSE_DISTANCE_M",
    "MIN_EPISODE_S",
    "OVERLAP_DEPTH_M",
    "STIMULATED_WITHIN_S",
    "Episode",
    "capsules_overlap",
    "close_episodes",
    "overlap_episodes",
    "pair_distances",
]

CLOSE_DISTANCE_M = 0.06
"""m: markers closer than this are cyborgs entangled (the paper's Fig. 4d, 4e)."""
MIN_EPISODE_S = 1.0
"""s closeness or an overlap must last to be an entanglement (see the module docstring)."""
BODY_LENGTH_M = 0.0625
"""m, a nominal cyborg's length: the middle of G. portentosa adults' 5 to 7.5 cm (a bag does
not say how long each insect is)."""
BODY_WIDTH_M = 0.03
"""m, a nominal cyborg's width with its backpack; the marker is taken to sit at the body's
centre, on its long axis."""
OVERLAP_DEPTH_M = 0.005
"""m one capsule must reach into the other to overlap (see the module docstring)."""
STIMULATED_WITHIN_S = 6.0
"""s: a cyborg pulsed this long before an episode began was still responding then (an
antennal turn then run lasts about 6 s at 2 V: Erickson et al. 2015)."""


class Episode(NamedTuple):
    """One entanglement: a pair of cyborgs entangled from ``start`` to ``end`` (s)."""

    start: float
    end: float
    ids: tuple[int, int]
    stimulated: tuple[bool, bool]  # each one pulsed within STIMULATED_WITHIN_S before start


def close_episodes(
    times: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    tracked: np.ndarray,
    ids: np.ndarray,
    pulses: list[tuple[float, int]],
) -> list[Episode]:
    """Every episode of markers under :data:`CLOSE_DISTANCE_M`, in order of start.

    ``times`` (k,) s; ``x``, ``y`` (k, n) m; ``tracked`` (k, n) bool (an untracked state ends
    an episode: nothing is known of it); ``ids`` (n,) cyborg ids; ``pulses``: (t s, id) of each
    applied pulse. An episode still under way at the end counts if it lasted long enough.
    """
    return _episodes(times, pair_distances(x, y, tracked)[2] < CLOSE_DISTANCE_M, ids, pulses)


def overlap_episodes(
    times: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    heading: np.ndarray,
    tracked: np.ndarray,
    ids: np.ndarray,
    pulses: list[tuple[float, int]],
) -> list[Episode]:
    """Every episode of bodies overlapping (:func:`capsules_overlap`), in order of start; the
    arguments as :func:`close_episodes`'s, and ``heading`` (k, n) rad."""
    a, b, distance = pair_distances(x, y, tracked)
    near = distance < BODY_LENGTH_M  # only bodies whose markers are this near can overlap
    f, p = np.nonzero(near)
    overlapping = np.zeros_like(near)
    overlapping[f, p] = capsules_overlap(
        np.column_stack((x[f, a[p]], y[f, a[p]])),
        heading[f, a[p]],
        np.column_stack((x[f, b[p]], y[f, b[p]])),
        heading[f, b[p]],
    )
    return _episodes(times, overlapping, ids, pulses)


def pair_distances(
    x: np.ndarray, y: np.ndarray, tracked: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every pair (a, b) of columns, a < b (np.triu_indices), and their markers' distance at
    each state ((k, p) m, inf where either is untracked)."""
    a, b = np.triu_indices(x.shape[1], 1)
    d = np.hypot(x[:, a] - x[:, b], y[:, a] - y[:, b])
    return a, b, np.where(tracked[:, a] & tracked[:, b], d, np.inf)


def capsules_overlap(
    centre_a: np.ndarray, heading_a: np.ndarray, centre_b: np.ndarray, heading_b: np.ndarray
) -> np.ndarray:
    """(m,) whether two nominal bodies overlap by :data:`OVERLAP_DEPTH_M` or more: capsules
    centred at ``centre_*`` ((m, 2) m), along ``heading_*`` ((m,) rad). Their axes' distance
    is under the width less the depth (0 when the axes cross)."""
    half = (BODY_LENGTH_M - BODY_WIDTH_M) / 2
    u = np.column_stack((np.cos(heading_a), np.sin(heading_a))) * half
    v = np.column_stack((np.cos(heading_b), np.sin(heading_b))) * half
    a0, a1, b0, b1 = centre_a - u, centre_a + u, centre_b - v, centre_b + v
    gap = np.minimum.reduce(
        [
            _to_segment(a0, b0, b1),
            _to_segment(a1, b0, b1),
            _to_segment(b0, a0, a1),
            _to_segment(b1, a0, a1),
        ]
    )
    return (gap < BODY_WIDTH_M - OVERLAP_DEPTH_M) | _crossing(a0, a1, b0, b1)


def _to_segment(p: np.ndarray, s0: np.ndarray, s1: np.ndarray) -> np.ndarray:
    """(m,) m from points p to segments s0-s1 (each (m, 2))."""
    d = s1 - s0
    t = np.clip(np.sum((p - s0) * d, axis=1) / np.sum(d * d, axis=1), 0.0, 1.0)
    return np.hypot(*(p - s0 - t[:, None] * d).T)


def _crossing(a0: np.ndarray, a1: np.ndarray, b0: np.ndarray, b1: np.ndarray) -> np.ndarray:
    """(m,) whether segments a0-a1 and b0-b1 cross (each end strictly on either side)."""

    def side(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        return np.sign(
            (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])
        )

    return (side(a0, a1, b0) * side(a0, a1, b1) < 0) & (side(b0, b1, a0) * side(b0, b1, a1) < 0)


def _episodes(
    times: np.ndarray, entangled: np.ndarray, ids: np.ndarray, pulses: list[tuple[float, int]]
) -> list[Episode]:
    """The runs of ``entangled`` ((k, p) bool, pair p = the p-th of np.triu_indices(n, 1)) that
    last :data:`MIN_EPISODE_S`, each with whether its cyborgs were stimulated at its start."""
    if len(ids) < 2 or len(times) < 2:
        return []
    a, b = np.triu_indices(len(ids), 1)
    pulse_times: dict[int, list[float]] = {}
    for t, cid in pulses:
        pulse_times.setdefault(int(cid), []).append(float(t))
    pulsed = {cid: np.sort(np.asarray(ts)) for cid, ts in pulse_times.items()}

    def stimulated(cid: int, at: float) -> bool:
        ts = pulsed.get(cid)
        if ts is None:
            return False
        k = np.searchsorted(ts, at, side="right")
        return bool(k and at - ts[k - 1] <= STIMULATED_WITHIN_S)

    episodes: list[Episode] = []
    padded = np.vstack((np.zeros(len(a), bool), entangled, np.zeros(len(a), bool))).astype(np.int8)
    edges = np.diff(padded, axis=0)
    for col in np.flatnonzero(entangled.any(axis=0)):
        starts = np.flatnonzero(edges[:, col] == 1)
        ends = np.flatnonzero(edges[:, col] == -1) - 1  # the last entangled state
        for s, e in zip(starts, ends, strict=True):
            start, end = float(times[s]), float(times[e])
            if end - start < MIN_EPISODE_S:
                continue
            pair = (int(ids[a[col]]), int(ids[b[col]]))
            episodes.append(
                Episode(start, end, pair, (stimulated(pair[0], start), stimulated(pair[1], start)))
            )
    return sorted(episodes)
