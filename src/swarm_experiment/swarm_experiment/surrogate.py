"""Sobol indices of the few parameters that matter, on a surrogate of the screened profiles.

A Sobol analysis of the simulator itself needs N (K + 2) profiles of three algorithms each
(thousands of trials for K = 5); the Morris screening has already run a few hundred profiles
over every range. So the indices are those of a quadratic response surface in the K parameters
with the largest mu* (every term to second order, least squares), fitted to the screening's
profiles, with the other parameters and the seeds left in its residual. What it is worth is
said beside it: its R^2 on trajectories it was not fitted to (each trajectory left out in turn),
which bounds the share of the output's variance the K parameters explain at all.

First- and total-order indices (SALib's Saltelli estimator, on the surrogate over the K
parameters' ranges) with 95 % intervals from refitting the surrogate to profiles drawn again
with replacement (the fit's uncertainty, which dominates the estimator's on a surrogate).
Pure numpy and SALib.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from SALib.analyze import sobol as sobol_analysis
from SALib.sample import sobol as sobol_sample

__all__ = ["SobolIndices", "Surrogate", "fit_surrogate", "sobol_indices"]

BASE_SAMPLES = 2048  # Saltelli's N: N (K + 2) evaluations of the surrogate
REFITS = 200  # bootstrap refits for the intervals
CONFIDENCE = 0.95


def terms(x: np.ndarray) -> np.ndarray:
    """(m, 1 + K + K (K + 1) / 2) the quadratic surface's terms of inputs scaled to [0, 1]."""
    i, j = np.triu_indices(x.shape[1])
    return np.hstack([np.ones((len(x), 1)), x, x[:, i] * x[:, j]])


class Surrogate(NamedTuple):
    """A quadratic surface over K parameters scaled to [0, 1] by their ranges."""

    names: list[str]
    bounds: list[list[float]]  # [low, high] of each, in its unit
    coefficients: np.ndarray  # of :func:`terms`
    r2_held_out: float  # R^2 on each trajectory when fitted to the others
    rmse_held_out: float  # in the output's unit
    profiles: int

    def scaled(self, points: np.ndarray) -> np.ndarray:
        """``points`` (m, K) in the parameters' units, scaled to [0, 1]."""
        low, high = np.asarray(self.bounds).T
        return (points - low) / (high - low)

    def __call__(self, unit: np.ndarray) -> np.ndarray:
        """The surface at ``unit`` (m, K), inputs scaled to [0, 1]."""
        return terms(unit) @ self.coefficients


def _least_squares(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.linalg.lstsq(terms(x), y, rcond=None)[0]


def fit_surrogate(
    names: Sequence[str],
    bounds: Sequence[Sequence[float]],
    points: np.ndarray,
    y: np.ndarray,
    groups: np.ndarray,
) -> Surrogate:
    """The quadratic surface in ``names`` (columns of ``points``, in their units) fitted to
    ``y``; held-out figures with each of ``groups`` (a trajectory's label per point) left out
    in turn. ValueError with fewer than two groups or fewer points than terms."""
    labels = np.unique(groups)
    ranges = [[float(low), float(high)] for low, high in bounds]
    surrogate = Surrogate(list(names), ranges, np.zeros(0), np.nan, np.nan, len(y))
    x = surrogate.scaled(np.asarray(points, dtype=float))
    if len(labels) < 2 or len(y) <= terms(x[:1]).shape[1]:
        raise ValueError("a held-out fit needs two or more trajectories and more points than terms")
    predicted = np.empty(len(y))
    for label in labels:
        out = groups == label
        predicted[out] = terms(x[out]) @ _least_squares(x[~out], y[~out])
    residual = float(np.sum((y - predicted) ** 2))
    total = float(np.sum((y - y.mean()) ** 2))
    return surrogate._replace(
        coefficients=_least_squares(x, y),
        r2_held_out=1.0 - residual / total if total > 0 else np.nan,
        rmse_held_out=float(np.sqrt(residual / len(y))),
    )


class SobolIndices(NamedTuple):
    """One parameter's first- and total-order index, each with its 95 % interval."""

    first: float
    first_low: float
    first_high: float
    total: float
    total_low: float
    total_high: float


def _indices(problem: dict, values: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    if np.ptp(values) == 0:  # a flat surface: no variance to share out
        return np.zeros(problem["num_vars"]), np.zeros(problem["num_vars"])
    si = sobol_analysis.analyze(
        problem, values, calc_second_order=False, num_resamples=2, seed=seed
    )
    return np.asarray(si["S1"]), np.asarray(si["ST"])


def sobol_indices(
    surrogate: Surrogate,
    points: np.ndarray,
    y: np.ndarray,
    seed: int = 1,
    refits: int = REFITS,
    base_samples: int = BASE_SAMPLES,
) -> dict[str, SobolIndices]:
    """Each parameter's indices on ``surrogate`` over its ranges, the intervals from
    ``refits`` refits to ``points``, ``y`` (the profiles it was fitted to) drawn again."""
    k = len(surrogate.names)
    problem = {"num_vars": k, "names": surrogate.names, "bounds": [[0.0, 1.0]] * k}
    sample = sobol_sample.sample(problem, base_samples, calc_second_order=False, seed=seed)
    design = terms(sample)
    first, total = _indices(problem, design @ surrogate.coefficients, seed)
    x = surrogate.scaled(np.asarray(points, dtype=float))
    rng = np.random.default_rng(seed)
    drawn = []
    for _ in range(refits):
        pick = rng.integers(0, len(y), len(y))
        drawn.append(_indices(problem, design @ _least_squares(x[pick], y[pick]), seed))
    tail = 100 * (1 - CONFIDENCE) / 2
    s1 = np.percentile([d[0] for d in drawn], [tail, 100 - tail], axis=0)
    st = np.percentile([d[1] for d in drawn], [tail, 100 - tail], axis=0)
    return {
        name: SobolIndices(*map(float, (first[j], *s1[:, j], total[j], *st[:, j])))
        for j, name in enumerate(surrogate.names)
    }
