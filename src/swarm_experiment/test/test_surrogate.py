"""The Sobol indices of the screening's surrogate: known indices of a known function recovered,
and a surface fitted to noise says, by its held-out R^2, that it explains nothing."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_experiment.surrogate import fit_surrogate, sobol_indices

NAMES = ["a", "b", "c"]
BOUNDS = [[0.0, 2.0], [10.0, 20.0], [-1.0, 1.0]]


def grid_points(trajectories: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Points on the screening's 4-level grid, labelled by trajectory, in the parameters' units."""
    rng = np.random.default_rng(seed)
    unit = rng.integers(0, 4, (trajectories * 20, 3)) / 3
    low, high = np.asarray(BOUNDS).T
    return low + unit * (high - low), np.repeat(np.arange(trajectories), 20)


def test_a_quadratic_models_indices_are_recovered_with_intervals_that_hold_them():
    points, groups = grid_points(4)
    u = (points - np.asarray(BOUNDS)[:, 0]) / np.ptp(BOUNDS, axis=1)
    y = 4 * u[:, 0] + 2 * u[:, 1] ** 2 + np.random.default_rng(2).normal(0, 0.01, len(u))
    s = fit_surrogate(NAMES, BOUNDS, points, y, groups)
    assert s.r2_held_out > 0.99 and s.rmse_held_out < 0.05
    got = sobol_indices(s, points, y, refits=40, base_samples=1024)
    # independent uniform inputs: Var(4 a) = 16 / 12, Var(2 b^2) = 4 (1/5 - 1/9), no interaction
    var_a, var_b = 16 / 12, 4 * (1 / 5 - 1 / 9)
    truth = {"a": var_a / (var_a + var_b), "b": var_b / (var_a + var_b), "c": 0.0}
    for name, value in truth.items():
        i = got[name]
        assert i.first == pytest.approx(value, abs=0.03) and i.total == pytest.approx(
            value, abs=0.03
        )
        assert i.first_low - 0.03 <= value <= i.first_high + 0.03, (name, i)


def test_a_surface_fitted_to_noise_explains_nothing_on_held_out_trajectories():
    points, groups = grid_points(4)
    y = np.random.default_rng(3).normal(0, 1, len(points))
    s = fit_surrogate(NAMES, BOUNDS, points, y, groups)
    assert s.r2_held_out < 0.05


def test_one_trajectory_cannot_hold_one_out():
    points, groups = grid_points(1)
    with pytest.raises(ValueError, match="two or more trajectories"):
        fit_surrogate(NAMES, BOUNDS, points, points[:, 0], groups)
