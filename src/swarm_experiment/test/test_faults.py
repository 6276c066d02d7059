"""The fault suite: hostile input and failures thrown at real node processes over real DDS and UDP,
each case with its own deadlines. A recorder killed with
SIGKILL is in test_bags.py; the simulated base station's exclusive socket in
test_arena_base_station.py.
"""

from __future__ import annotations

import math
import socket
import time
from dataclasses import replace

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped

from cyborg_common.contract import PlanMode
from cyborg_common.ros.heartbeat import HEARTBEAT, status_name
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm_state import from_msg
from cyborg_msgs.msg import BackpackStatus, PlanRound, Stimulus, StimulusRound, SwarmState
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.mocap_feed import MocapFeed, N
from cyborg_test_common.rounds import plan_round_msg, pulses_of, stimulus_round_msg
from cyborg_test_common.udp_peer import UdpBaseStation, pulse, stimulus
from swarm_experiment.graph import LEADER, PLANNERS, TRACKER, SimExperiment, node, sim_graph
from swarm_experiment.sim_run import free_udp_ports

pytestmark = pytest.mark.graph
DAY = 86400.0  # s


def diag_values(diags: list, name: str) -> dict[str, str] | None:
    """The newest values of the status ``name`` on /diagnostics."""
    for arr in reversed(list(diags)):
        for st in arr.status:
            if st.name == name:
                return {kv.key: kv.value for kv in st.values} | {"_message": st.message}
    return None


class Plans:
    """Steering plans for some cyborgs at 10 Hz from the probe (o_des at +90 deg: the feed's
    bodies walk along +x, so the tracker steers them left every pulse)."""

    def __init__(self, probe, ids: tuple[int, ...]):
        self.pub = probe.publisher("/swarm/plans", PlanRound, RELIABLE)
        self.round = plan_round_msg(
            [(cid, PlanMode.MOVE_TOWARD_CROWD, math.pi / 2, (1.0, 3.0)) for cid in ids]
        )
        self.timer = probe.node.create_timer(0.1, lambda: self.pub.publish(self.round))


def test_mocap_time_faults_wrong_frames_and_unseen_bodies(graph, probe):
    states = probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    stimuli = probe.subscribe("/swarm/stimulus", StimulusRound, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    # (the feed's bodies walk on along +x: a field large enough for the test's minute)
    field = "arena_frame.bounds:=[0.0, 20.0, 0.0, 20.0]"
    graph.run("mocap_bridge", "mocap_bridge", "--ros-args", "-p", "input:=poses", "-p", field)
    graph.run("stim_tracker", "stim_tracker")
    feed = MocapFeed(probe)
    feed.silent.add(19)  # never seen
    Plans(probe, (3, 8))

    def stimulated_after(cid: int, t: float) -> bool:
        return any(p.pulse.cyborg_id == cid and p.stamp > t for p in pulses_of(stimuli))

    def latest():
        return from_msg(states[-1]) if states else None

    try:
        wait_until(lambda: stimulated_after(8, 0.0), 60, "the tracker stimulating cyborg 8")
        s = latest()
        # a body never seen: at 0, untracked, and no NaN anywhere in the state
        assert not s.tracked[19] and (s.x[19], s.y[19], s.last_valid_pose_time[19]) == (0, 0, 0)
        for name in ("last_valid_pose_time", "x", "y", "heading", "vx", "vy", "speed"):
            assert all(map(math.isfinite, getattr(s, name))), name

        # 1. 0.2 s of poses stamped a day ahead: dropped, the state's stamp stays on the bridge's
        # clock, and cyborg 8 is stimulated again right after
        feed.stamp_offset[8] = DAY
        time.sleep(0.2)
        del feed.stamp_offset[8]
        t_fault = time.time()
        wait_until(lambda: stimulated_after(8, t_fault + 1.0), 10, "cyborg 8 stimulated again")
        s = latest()
        assert s.tracked[8] and abs(s.stamp - time.time()) < 5.0
        values = wait_until(
            lambda: (
                (v := diag_values(diags, "mocap_bridge: cyborg08"))
                and int(v["dropped_future_stamp"]) > 0
                and v
            ),
            10,
            "the future stamps counted",
        )
        assert int(values["dropped_future_stamp"]) >= 5

        # the mocap clock steps back 30 s (its PC restarted): every body re-acquired, stimulated
        for k in range(N):
            feed.stamp_offset[k] = -30.0
        t_step = time.time()
        wait_until(
            lambda: (x := latest()) and x.tracked[:19].all() and x.stamp > t_step + 0.5,
            10,
            "every body re-acquired on the stepped-back clock",
        )
        wait_until(
            lambda: stimulated_after(3, t_step + 1.0) and stimulated_after(8, t_step + 1.0),
            10,
            "stimulation on the stepped-back clock",
        )
        assert abs(latest().stamp - time.time()) < 5.0  # the state stays on the bridge's clock

        # 2. a pose in another frame is dropped and counted; the body does not move
        before = latest().x[5]
        foreign = PoseStamped()
        foreign.header.frame_id = "camera"
        foreign.header.stamp.sec = int(time.time() - 30.0) + 1
        foreign.pose.position.x, foreign.pose.position.y = 3.0, 3.0
        foreign.pose.orientation.w = 1.0

        def counted() -> bool:
            # mocap is best effort: a lone pose may be lost on a loaded machine, so another
            # replaces the next pose until one is counted
            if 5 not in feed.bad:
                feed.bad[5] = foreign
            v = diag_values(diags, "mocap_bridge: cyborg05")
            return bool(v and int(v["dropped_wrong_frame"]) >= 1)

        wait_until(counted, 10, "the pose in another frame counted", poll=0.5)
        feed.bad.pop(5, None)
        assert all(abs(from_msg(m).x[5] - before) < 0.1 for m in list(states)[-20:])
    finally:
        feed.close()


def test_dead_nodes_are_noticed_restarted_and_stimulation_resumes(graph, probe):
    applied = probe.subscribe("/radio/applied", Stimulus, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    exp = SimExperiment(algorithm="individual", cyborgs=5, duration=600.0)
    nodes = sim_graph(exp, None, *free_udp_ports(2))
    started = dict(zip((n.name for n in nodes), graph.start_all(nodes, timeout=60), strict=True))
    failures: list[str] = []
    graph.supervise(on_failure=failures.append)

    def followers_applied_since(mark: int) -> bool:
        """Whether a follower's stimulus was applied after the first ``mark`` ones."""
        return any(m.cyborg_id != 0 for m in list(applied)[mark:])

    wait_until(lambda: followers_applied_since(0), 60, "followers stimulated")
    # heartbeats come once a second on the steady clock, so stimulation can come first
    expected = {
        status_name(name, HEARTBEAT)
        for name in ("mocap_bridge", "swarm_planners", "leader_planner", "stim_tracker")
    }
    wait_until(
        lambda: expected <= {st.name for arr in list(diags) for st in arr.status},
        20,
        "every node's heartbeat",
    )

    # the followers' planners die: the tracker says their cyborgs went silent, the supervisor
    # restarts them, and stimulation of the followers resumes
    started[PLANNERS].signal(9)
    wait_until(
        lambda: (v := diag_values(diags, "stim_tracker: planners")) and "1 2 3 4" in v["silent"],
        20,
        "the tracker marking the followers' planner silent",
    )
    wait_until(lambda: graph.restarts.get(PLANNERS) == 1, 20, "the planners restarted")
    mark = len(applied)
    wait_until(lambda: followers_applied_since(mark), 60, "followers stimulated after restart")

    # the tracker dies: restarted, and stimulation resumes
    tracker = next(p for p in graph.processes if p.label == TRACKER)
    tracker.signal(9)
    wait_until(lambda: graph.restarts.get(TRACKER) == 1, 20, "the tracker restarted")
    mark = len(applied)
    wait_until(lambda: followers_applied_since(mark), 60, "stimulation after the tracker restart")
    assert not failures and graph.supervision_failed is None


def test_radio_applies_only_what_was_acknowledged_and_refuses_what_cannot_be_sent(graph, probe):
    base = UdpBaseStation()
    applied = probe.subscribe("/radio/applied", Stimulus, RELIABLE)
    unacked = probe.subscribe("/radio/unacknowledged", Stimulus, RELIABLE)
    status = probe.subscribe("/radio/status", BackpackStatus, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    pub = probe.publisher("/swarm/stimulus", StimulusRound, RELIABLE)
    (local_port,) = free_udp_ports(1)
    graph.run(
        "backpack_radio",
        "backpack_radio",
        "--ros-args",
        "-p",
        f"udp.remote_port:={base.port}",
        "-p",
        f"udp.local_port:={local_port}",
        "-p",
        "status_rate:=10.0",
    )
    try:
        probe.wait_for_subscribers("/swarm/stimulus")
        wait_until(
            lambda: any(s.link_state == BackpackStatus.LINK_UP for s in list(status)),
            30,
            "the link up",
        )
        pub.publish(stimulus(1, 2.0))
        first = probe.wait_for_messages("/radio/applied")[0]
        assert first.cyborg_id == 1 and first.amplitude == pytest.approx(2.0)

        # 4. a 3 s radio outage: what goes out is never reported applied, it is reported
        # unacknowledged (or refused once the link is known down) and counted
        base.acking = False
        time.sleep(0.3)  # acks already on their way are read
        n_applied = len(applied)
        t_end = time.monotonic() + 3.0
        sent_before = len(base.commands())
        while time.monotonic() < t_end:
            pub.publish(stimulus(2, 2.0))
            time.sleep(0.1)
        assert len(base.commands()) > sent_before  # frames did go out during the outage
        assert len(applied) == n_applied
        wait_until(lambda: unacked, 10, "the unacknowledged stimuli reported")
        assert all(m.cyborg_id == 2 for m in unacked)
        wait_until(
            lambda: any(s.cyborg_id == 2 and s.commands_unacknowledged >= 1 for s in status),
            10,
            "unacknowledged counted on /radio/status",
        )
        base.acking = True
        wait_until(
            lambda: any(s.link_state == BackpackStatus.LINK_UP for s in list(status)[-5:]),
            30,
            "the link up again",
        )
        pub.publish(stimulus(3, 2.0))
        wait_until(lambda: any(m.cyborg_id == 3 for m in applied), 10, "applied again")

        # 7. a frequency that is 0 on the wire is refused and counted; a NaN field is malformed
        zero_hz = stimulus_round_msg(replace(pulse(4, 2.0), pulse_frequency=0.3))
        nan_field = stimulus_round_msg(replace(pulse(4, 2.0), heading_error=math.nan))
        sent_before = len(base.commands())
        pub.publish(zero_hz)
        pub.publish(nan_field)
        wait_until(
            lambda: (
                (v := diag_values(diags, "backpack_radio: backpack 4"))
                and v["refused_below_resolution"] == "1"
                and (r := diag_values(diags, "backpack_radio: link"))
                and r["malformed_requests"] == "1"
            ),
            10,
            "the 0 Hz stimulus refused and the NaN one counted malformed",
        )
        assert not any(c.backpack_id == 4 for c in base.commands()[sent_before:])
        assert not any(m.cyborg_id == 4 for m in applied)
        for m in list(applied) + list(unacked):
            assert all(
                math.isfinite(getattr(m, f))
                for f in ("amplitude", "duration", "pulse_frequency", "heading_error", "speed")
            )
        assert all(math.isfinite(s.battery) for s in status)
    finally:
        base.close()


def test_a_taken_port_is_a_clear_error_not_a_shared_socket(graph):
    # 6. the simulated base station binds exclusively: a port in use stops arena_sim at start-up
    # with the reason, and the radio driver says why its transport cannot open
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as holder:
        holder.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        holder.bind(("127.0.0.1", 0))
        port = holder.getsockname()[1]
        sim = graph.run("arena_sim", "arena_sim", "--ros-args", "-p", f"base_station.port:={port}")
        assert sim.wait(timeout=60) == 2
        assert f"cannot bind UDP 127.0.0.1:{port}" in sim.output()
        radio = graph.run(
            "backpack_radio", "backpack_radio", "--ros-args", "-p", f"udp.local_port:={port}"
        )
        radio.wait_for_output(f"radio transport: cannot bind UDP ('127.0.0.1', {port})", 30)


def test_a_node_that_keeps_exiting_ends_the_run_after_bounded_restarts(graph):
    failures: list[str] = []
    graph.start(node(LEADER, {"goal.radius": -1.0}))  # a start-up error: it exits at once
    graph.supervise(max_restarts=2, on_failure=failures.append, period=0.1)
    wait_until(lambda: failures, 90, "the supervisor giving up")
    assert graph.restarts[LEADER] == 2 and "after 2 restarts" in failures[0]
    assert [p.label for p in graph.processes] == [f"{LEADER}.restart2"]
    assert "goal.radius" in graph.processes[0].output()
