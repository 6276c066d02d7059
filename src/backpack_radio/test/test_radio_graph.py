"""backpack_radio as a process over UDP: stimulus rounds in, a frame a round out, acks back,
applied and status right, 10 V leaves as 2.5 V, a non-finite pulse refused and counted, e-stop
within a tick, refusals published with their reasons, watchdog, foreign datagrams dropped.
"""

from __future__ import annotations

import socket
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import SetBool

from cyborg_common.contract import StimulusKind
from cyborg_common.radio_protocol import Ack, Frame, StimulusBatch, encode
from cyborg_common.ros.qos import RELIABLE
from cyborg_msgs.msg import BackpackStatus, RefusedStimulus, Stimulus, StimulusRound
from cyborg_test_common.graph_harness import wait_until
from cyborg_test_common.rounds import stimulus_round_msg
from cyborg_test_common.udp_peer import UdpBaseStation, pulse, stimulus
from swarm_experiment.sim_run import free_udp_port

pytestmark = pytest.mark.graph


def test_radio_node_over_udp(graph, probe):
    base = UdpBaseStation()
    local_port = free_udp_port()
    applied = probe.subscribe("/radio/applied", Stimulus, RELIABLE)
    refused = probe.subscribe("/radio/refused", RefusedStimulus, RELIABLE)
    status = probe.subscribe("/radio/status", BackpackStatus, RELIABLE)
    diags = probe.subscribe("/diagnostics", DiagnosticArray, RELIABLE)
    pub = probe.publisher("/swarm/stimulus", StimulusRound, RELIABLE)
    radio = graph.run(
        "backpack_radio",
        "backpack_radio",
        "--ros-args",
        "-p",
        f"udp.remote_port:={base.port}",
        "-p",
        f"udp.local_port:={local_port}",
        "-p",
        "link.command_timeout:=1.0",
        "-p",
        "status_rate:=10.0",
    )
    try:

        def counted(key: str, value: str) -> bool:
            """Whether the radio's latest link diagnostics say ``key`` is ``value``."""
            return any(
                st.name == "backpack_radio: link"
                and any(kv.key == key and kv.value == value for kv in st.values)
                for d in diags[-5:]
                for st in d.status
            )

        def latest_status(cid: int):
            return next((s for s in reversed(status) if s.cyborg_id == cid), None)

        wait_until(
            lambda: (s := latest_status(3)) and s.link_state == BackpackStatus.LINK_UP,
            30,
            "backpack 3 up",
        )
        probe.wait_for_subscribers("/swarm/stimulus")

        # a 10 V request leaves as 2.5 V, and /radio/applied says exactly what was sent
        pub.publish(stimulus(3, 10.0))
        wait_until(lambda: base.commands(), 10, "a command frame at the base station")
        cmd = base.commands()[0]
        assert (cmd.backpack_id, cmd.amplitude_mv, cmd.duration_ms, cmd.frequency_hz) == (
            3,
            2500,
            500,
            50,
        )
        a = probe.wait_for_messages("/radio/applied")[0]
        assert (a.cyborg_id, a.kind, a.amplitude, a.duration) == (3, Stimulus.KIND_LEFT, 2.5, 0.5)
        assert a.heading_error == pytest.approx(0.7)
        s = wait_until(
            lambda: (s := latest_status(3)) and s.frames_acked >= 1 and s, 10, "the frame acked"
        )
        assert (
            s.commands_clamped == 1
            and s.frames_sent == 1
            and s.stimulated_time == pytest.approx(0.5)
        )
        assert s.battery == pytest.approx(3.8)

        # watchdog: no request for command_timeout (1 s) gives a stop-all; the request reached the
        # radio at most one 50 ms tick before its command frame reached the base station
        t_frame = next(ts for ts, f in base.frames if isinstance(f.body, StimulusBatch))
        wait_until(lambda: base.stops_after(t_frame), 5, "the watchdog's stop-all")
        assert 0.9 <= base.stops_after(t_frame)[0] - t_frame <= 1.5

        # a round leaves in one frame at once; a non-finite pulse in it is refused and counted
        n_frames = len(base.frames)
        pub.publish(stimulus_round_msg(pulse(5, 1.0), pulse(6, float("nan")), pulse(7, 1.5)))
        wait_until(
            lambda: any(c.backpack_id == 7 for c in base.commands()), 10, "the round's frame"
        )
        (batch,) = [f.body for _, f in base.frames[n_frames:] if isinstance(f.body, StimulusBatch)]
        assert [c.backpack_id for c in batch.commands] == [5, 7]
        wait_until(lambda: counted("malformed_requests", "1"), 10, "the non-finite pulse counted")

        # unknown backpack: refused, never sent
        pub.publish(stimulus(99, 1.0))
        wait_until(
            lambda: counted("refused_unknown_backpack", "1"), 10, "the unknown backpack refused"
        )
        assert all(c.backpack_id != 99 for c in base.commands())
        wait_until(lambda: refused, 10, "the refusal published")
        assert (refused[0].stimulus.cyborg_id, refused[0].reason) == (99, "unknown_backpack")

        # e-stop: the service sends stop-all before it answers, so the stop-all is at the base
        # station
        # within one control tick (50 ms) of the answer reaching us, however loaded the machine (an
        # absolute bound from the call would time the scheduler). Then nothing gets through.
        client = probe.node.create_client(SetBool, "/radio/estop")
        assert client.wait_for_service(timeout_sec=10)
        t_call = time.monotonic()
        future = client.call_async(SetBool.Request(data=True))
        wait_until(future.done, 10, "the e-stop service", poll=0.001)
        t_answer = time.monotonic()
        assert future.result().success
        wait_until(lambda: base.stops_after(t_call), 5, "stop-all after the e-stop")
        assert base.stops_after(t_call)[0] - t_answer < 0.05
        n_cmds, n_applied = len(base.commands()), len(applied)
        for cid in (1, 2, 3):
            pub.publish(stimulus(cid, 2.0))
        wait_until(
            lambda: (s := latest_status(2)) and s.estop and s.commands_refused >= 1,
            10,
            "refused in e-stop",
        )
        assert len(base.commands()) == n_cmds and len(applied) == n_applied
        # each refused request is published with why: what the e-stop held back is visible
        wait_until(lambda: len(refused) >= 4, 10, "the e-stop's refusals published")
        assert [(r.stimulus.cyborg_id, r.reason) for r in refused[1:4]] == [
            (1, "estop"),
            (2, "estop"),
            (3, "estop"),
        ]
        assert refused[2].stimulus.amplitude == pytest.approx(2.0)
        wait_until(
            lambda: len(base.stops_after(t_call)) >= 3,
            5,
            "stop-all repeated while the e-stop is set",
        )
        assert len(base.commands()) == n_cmds

        future = client.call_async(SetBool.Request(data=False))
        wait_until(future.done, 10, "the e-stop cleared")
        pub.publish(stimulus(4, 1.5, StimulusKind.ACCELERATE))
        wait_until(
            lambda: any(c.backpack_id == 4 for c in base.commands()), 10, "commands flow again"
        )

        # a datagram from any other source is dropped and counted
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as foreign:
            foreign.sendto(encode(Frame(0, Ack(0))), ("127.0.0.1", local_port))
        wait_until(lambda: counted("rx_foreign_dropped", "1"), 10, "foreign dropped")
        t_stop = time.monotonic()
        assert radio.stop() == 0
        wait_until(lambda: len(base.stops_after(t_stop)) >= 3, 5, "shutdown's repeated stop-all")
    finally:
        base.close()


def test_max_amplitude_above_2_5_volts_is_a_start_up_error(graph):
    radio = graph.run(
        "backpack_radio", "backpack_radio", "--ros-args", "-p", "safety.max_amplitude:=3.0"
    )
    assert radio.wait(timeout=30) == 2
    assert "never raised above 2.5 V" in radio.output()
