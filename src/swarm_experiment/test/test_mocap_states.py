"""A lab's own recording, its mocap driver's per-body poses and /radio/applied but no
/swarm/state, measured through the bridge's estimator: the tracks and the fit come out as from
the states the bridge published."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from arena_sim.model import InsectModel
from arena_sim.world import DEFAULTS
from cyborg_common.parameter import from_values
from swarm_bag.bag import Bag
from swarm_bag.types import typestore
from swarm_bag.writer import BagWriter
from swarm_experiment.execution import run_trial
from swarm_experiment.metrics import RunData, last_at_each_time
from swarm_experiment.model_fit import fit_runs
from swarm_experiment.report import run_from_bag

POSE = "geometry_msgs/msg/PoseStamped"
STIMULUS = "cyborg_msgs/msg/Stimulus"


def write_lab_bag(path, run: RunData) -> None:
    """The run as a lab's ``ros2 bag record`` of vrpn_mocap and the radio would hold it: one
    PoseStamped topic per body (its marker at each state's time) and the acknowledged pulses."""
    store = typestore()
    t = store.types
    writer = BagWriter(path, store)
    for k in range(len(run.ids)):
        writer.add_topic(f"/vrpn_mocap/cyborg{k:02d}/pose", POSE)
    writer.add_topic("/radio/applied", STIMULUS)

    def header(s: float):
        stamp = t["builtin_interfaces/msg/Time"](sec=int(s), nanosec=round((s % 1) * 1e9))
        return t["std_msgs/msg/Header"](stamp=stamp, frame_id="world")

    assert run.heading is not None
    pulses = sorted(run.applied)
    for i, s in enumerate(run.times):
        for k in np.flatnonzero(run.tracked[i]):
            h = float(run.heading[i, k])
            pose = t["geometry_msgs/msg/Pose"](
                position=t["geometry_msgs/msg/Point"](x=run.x[i, k], y=run.y[i, k], z=0.02),
                orientation=t["geometry_msgs/msg/Quaternion"](
                    x=0.0, y=0.0, z=math.sin(h / 2), w=math.cos(h / 2)
                ),
            )
            msg = t[POSE](header=header(s), pose=pose)
            writer.write(
                f"/vrpn_mocap/cyborg{k:02d}/pose", round(s * 1e9), store.serialize_cdr(msg, POSE)
            )
        while pulses and pulses[0].time <= s:
            p = pulses.pop(0)
            msg = t[STIMULUS](
                header=header(p.time),
                cyborg_id=p.cyborg_id,
                kind=p.kind,
                amplitude=p.amplitude,
                duration=p.duration,
                pulse_frequency=50.0,
                heading_error=0.0,
                speed=0.0,
            )
            writer.write("/radio/applied", round(p.time * 1e9), store.serialize_cdr(msg, STIMULUS))
    writer.close()


def at_step_times(run: RunData) -> RunData:
    """The run's last state at each of its distinct times (the headless graph records the
    mocap frames of a physics step under the step's time): a marker at 20 Hz."""
    last = last_at_each_time(run.times)
    assert run.heading is not None
    return replace(
        run,
        times=run.times[last],
        x=run.x[last],
        y=run.y[last],
        tracked=run.tracked[last],
        heading=run.heading[last],
    )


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
