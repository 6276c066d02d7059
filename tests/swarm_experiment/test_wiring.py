"""One wiring: the headless transport equals the nodes' message path.

The batch's :class:`HeadlessGraph` hands each hop's value straight to the next core. Here a
subclass puts every hop through the message the nodes exchange, serialised to CDR and back as
DDS carries it, with the nodes' own conversion functions (arena_sim's mocap frame message, the
bridge's reading of it, the swarm state's, the planning round's and the stimulus round's
messages). Same seed, same configuration (with a scripted marker loss, which the nodes apply):
the tracker must decide the same pulses for the first simulated minute: the same cyborgs, kinds,
amplitudes and times, and the values it reports of the state that caused it (heading error,
speed) to the precision of the Stimulus message's float32 fields.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import deserialize_message, serialize_message

from arena_sim.node import pose_msg
from cyborg_common import mocap_frame, plan_round
from cyborg_common import pulse as pulse_msg
from cyborg_common.arena_frame import arena_frame_from_values
from cyborg_common.stamps import wire_time
from cyborg_common.swarm_state import fill_msg, from_msg
from cyborg_msgs.msg import MocapFrame, PlanRound, StimulusRound, SwarmState
from mocap_bridge.estimator import estimator_from_values
from mocap_bridge.node import pose_of
from swarm_experiment.graph import ARENA_SIM, BRIDGE, SimExperiment, sim_graph
from swarm_experiment.headless import HeadlessGraph

TRIAL = 45.0  # s: the leader lost at 20 s for 6 s (LEADER_LOSS), then as long again
LEADER_LOSS = "cyborg00@20+6"  # the leader's marker lost at 20 s for 6 s, as in the paper's Exp 2


def decisions(pulses) -> list[tuple]:
    """What a pulse decides: when, for whom, which kind, how strong (V, to the wire's float32), how
    long."""
    return [
        (t, p.cyborg_id, p.kind, round(p.amplitude, 6), p.duration, p.pulse_frequency)
        for t, p in pulses
    ]


def over_the_wire(msg):
    return deserialize_message(serialize_message(msg), type(msg))


class MessageWiring(HeadlessGraph):
    """Every hop through its message, as between the node processes."""

    def deliver_frame(self, frame):
        shown = frame.shown(self.swarm.bodies)
        msg = over_the_wire(mocap_frame.fill_msg(MocapFrame(), shown, "world"))
        return mocap_frame.from_msg(msg)

    def deliver_state(self, state):
        return from_msg(over_the_wire(fill_msg(SwarmState(), state)))

    def deliver_round(self, plans):
        return plan_round.from_msg(over_the_wire(plan_round.fill_msg(PlanRound(), plans)))

    def deliver_pulses(self, pulses, state):
        msg = pulse_msg.fill_round(StimulusRound(), pulses, state.stamp, state.frame_id)
        received, refused = pulse_msg.round_from_msg(over_the_wire(msg))
        assert not refused
        return received


def graph(algorithm: str) -> list:
    nodes = sim_graph(SimExperiment(algorithm=algorithm, seed=3, duration=TRIAL))
    return [
        replace(n, parameters={**n.parameters, "mocap.scripted_occlusions": LEADER_LOSS})
        if n.name == ARENA_SIM
        else n
        for n in nodes
    ]


@pytest.mark.long
def test_headless_and_message_wiring_decide_identical_pulses_through_a_marker_loss():
    for algorithm in ("tgi", "boids", "tgi_gather"):
        headless = HeadlessGraph(graph(algorithm), algorithm, 3)
        wired = MessageWiring(graph(algorithm), algorithm, 3)
        headless.run(TRIAL, stop_when_arrived=False)
        wired.run(TRIAL, stop_when_arrived=False)
        assert len(headless.record.pulses) > 100, algorithm
        assert decisions(headless.record.pulses) == decisions(wired.record.pulses), algorithm
        for (_, a), (_, b) in zip(headless.record.pulses, wired.record.pulses):
            assert abs(a.heading_error - b.heading_error) < 1e-6 and abs(a.speed - b.speed) < 1e-8
        assert headless.record.applied == wired.record.applied, algorithm


def test_the_nodes_scripted_marker_loss_reaches_the_headless_bridge():
    g = HeadlessGraph(graph("tgi"), "tgi", 3)
    g.run(30.0, stop_when_arrived=False)
    run = g.run_data()
    leader = list(run.ids).index(run.leader_id)
    lost = [t for t, seen in zip(run.times, run.tracked[:, leader]) if not seen]
    # untracked from the tracking timeout (0.5 s) after the loss until the marker is back at 26 s
    assert lost and 20.5 < min(lost) < 20.6 and 25.9 < max(lost) <= 26.0


def test_a_pose_message_carries_what_the_bridge_reads():
    msg = PoseStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500_000_000
    msg.pose.position.x, msg.pose.orientation.w = 1.25, 1.0
    stamp, position, orientation = pose_of(msg)
    assert stamp == 12.5 and position == (1.25, 0.0, 0.0) and orientation == (0.0, 0.0, 0.0, 1.0)


class PerBodyPoses(HeadlessGraph):
    """The bridge fed as vrpn_mocap feeds it: one PoseStamped per visible body, besides the
    frame message the simulated graph uses; both estimates are kept."""

    def __init__(self, *args):
        super().__init__(*args)
        nodes = args[0]
        bridge = next(n for n in nodes if n.name == BRIDGE).values()
        self.pose_estimator = estimator_from_values(
            bridge, self.swarm, arena_frame_from_values(bridge)
        )
        self.differences: list[float] = []

    def deliver_frame(self, frame):
        for i in np.flatnonzero(frame.visible):
            stamp, position, orientation = pose_of(over_the_wire(pose_msg(frame, i, "world")))
            self.pose_estimator.add_pose(
                self.swarm.bodies[i], stamp, wire_time(self.engine.t), position, orientation
            )
        return super().deliver_frame(frame)

    def deliver_state(self, state):
        other = self.pose_estimator.snapshot(wire_time(self.engine.t))
        assert np.array_equal(other.tracked, state.tracked)
        self.differences.append(
            max(
                float(np.nanmax(np.abs(getattr(other, f) - getattr(state, f))))
                for f in ("x", "y", "heading", "vx", "vy")
            )
        )
        return state


@pytest.mark.long
def test_per_body_poses_and_frame_messages_give_the_bridge_the_same_state():
    g = PerBodyPoses(graph("tgi"), "tgi", 3)
    g.run(20.0, stop_when_arrived=False)
    assert len(g.differences) > 1900  # a state per 100 Hz frame
    assert max(g.differences) == 0.0


class ArrivedOnRecord(HeadlessGraph):
    """The published states put the whole swarm on the goal point from 5 s on, while the insects
    themselves are still at the start."""

    def deliver_state(self, state):
        if state.stamp < 5.0:
            return state
        gx, gy, _ = self.goal
        return replace(state, x=np.full_like(state.x, gx), y=np.full_like(state.y, gy))


def test_a_trial_stops_when_its_recorded_state_has_arrived_whatever_the_truth():
    g = ArrivedOnRecord(graph("tgi"), "tgi", 3)
    run = g.run(TRIAL)
    truth_at_goal = np.hypot(g.engine.pos[:, 0] - g.goal[0], g.engine.pos[:, 1] - g.goal[1])
    assert truth_at_goal.min() > 1.0  # the insects are nowhere near the goal
    # stopped on the first such state (physics and states at 20 Hz)
    assert 5.0 <= run.times[-1] < 5.1 and g.engine.t < 5.1
