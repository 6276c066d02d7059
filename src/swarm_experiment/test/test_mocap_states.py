"""A lab's own recording, its mocap driver's per-body poses and /radio/applied but no
/swarm/state, measured through the bridge's estimator: the tracks and the fit come out as from
the states the bridge published."""

from __future__ import annotations

import numpy as np
import pytest

from arena_sim.model import InsectModel
from arena_sim.world import DEFAULTS
from cyborg_common.parameter import from_values
from cyborg_test_common.lab_bag import at_step_times, write_lab_bag
from swarm_bag.bag import Bag
from swarm_experiment.execution import run_trial
from swarm_experiment.model_fit import fit_runs
from swarm_experiment.report import run_from_bag


def test_a_bag_of_poses_and_pulses_is_measured_as_the_bridge_would_have_it(tmp_path):
    run = at_step_times(run_trial("tgi", 3, "paper", 120.0, stop_when_arrived=False))
    write_lab_bag(tmp_path / "lab", run)
    again = run_from_bag(Bag(tmp_path / "lab"), (0.0, 0.0, 0.0), None, None, fixed_goal=True)
    assert len(again.ids) == 20 and abs(again.duration - run.duration) < 0.5
    assert len(again.applied) == len(run.applied)
    # each state from the poses beside the state the run's bridge gave at that time
    k = np.searchsorted(run.times, again.times[10:-10]).clip(0, len(run.times) - 1)
    both = again.tracked[10:-10] & run.tracked[k]
    error = np.hypot(again.x[10:-10] - run.x[k], again.y[10:-10] - run.y[k])[both]
    assert both.mean() > 0.95 and np.median(error) < 0.01  # m: one state period's walk at most
    default = from_values(InsectModel, DEFAULTS.load())
    direct = {v.name: v for v in fit_runs([run], default).values}
    via_bag = {v.name: v for v in fit_runs([again], default).values}
    determined = [n for n, v in direct.items() if v.value is not None]
    assert "rest_bout_mean" in determined
    for name in determined:
        assert via_bag[name].value == pytest.approx(direct[name].value, rel=0.2), name
