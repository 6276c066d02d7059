"""A lab's bag written from a simulated run, for the tests that read bags as a lab's: one
PoseStamped topic per body, as vrpn_mocap publishes them, and the acknowledged pulses, as
``ros2 bag record`` of the driver and the radio would hold them."""

from __future__ import annotations

import math

import numpy as np

from swarm_bag.types import typestore
from swarm_bag.writer import BagWriter
from swarm_experiment.metrics import RunData, last_at_each_time, states_at

__all__ = ["at_step_times", "write_lab_bag"]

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
        for k in np.flatnonzero(run.tracked[i]).tolist():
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
    return states_at(run, last_at_each_time(run.times))
