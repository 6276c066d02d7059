"""The graph harness and the shared node runner, with real processes over Fast DDS."""

from __future__ import annotations

import signal

import numpy as np
import pytest

from cyborg_common.ros.qos import RELIABLE
from cyborg_common.swarm_state import from_msg
from cyborg_msgs.msg import SwarmState
from cyborg_test_common import FIXTURES
from cyborg_test_common.graph_harness import wait_until

pytestmark = pytest.mark.graph
TALKER = FIXTURES / "talker.py"


def test_messages_cross_processes_with_their_values(graph, probe):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    talker = graph.run_python(TALKER, "--ros-args", "-p", "size:=20", "-p", "rate:=50.0")
    msgs = probe.wait_for_messages("/swarm/state", count=10)
    s = from_msg(msgs[-1])
    assert len(s) == 20
    np.testing.assert_allclose(s.x, np.arange(20) * 0.1)
    assert s.tracked.all() and s.role[0] == 0 and (s.role[1:] == 1).all()
    seqs = [int(m.header.frame_id[3:]) for m in msgs]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)
    assert talker.stop() == 0


def test_topic_check_through_ros2_run_sees_live_and_dead_topics(graph):
    graph.run_python(
        TALKER, "--ros-args", "-p", "rate:=40"
    )  # an integer for a float parameter is taken
    check = graph.run(
        "cyborg_common",
        "topic_check",
        "/swarm/state",
        "/no/such/topic",
        "--timeout",
        "15",
        "--window",
        "3",
        "--min-rate",
        "20",
    )  # 3 s: a stall averages out
    assert check.wait(timeout=60) == 1
    out = check.output()
    assert "OK   /swarm/state" in out, out
    rate = float(out.split("OK   /swarm/state ")[1].split()[0])
    assert 30 <= rate <= 50, out
    assert "DEAD /no/such/topic" in out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_runner_exits_cleanly_on_signal(graph, probe, sig):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    talker = graph.run_python(TALKER)
    probe.wait_for_messages("/swarm/state", count=3)
    talker.signal(sig)
    assert talker.wait(timeout=20) == 0, talker.output()
    out = talker.output()
    assert "Traceback" not in out, out
    assert "talker released" in out, out  # destroy_node ran: resources released


def test_runner_refuses_bad_parameters_with_a_clear_error(graph):
    talker = graph.run_python(TALKER, "--ros-args", "-p", "rate:=-1.0")
    assert talker.wait(timeout=30) == 2
    out = talker.output()
    assert "bad parameters: parameter 'rate' = -1.0 is invalid: must be > 0" in out, out
    assert "Traceback" not in out


def test_harness_kills_a_process_that_ignores_sigint(graph):
    stubborn = graph.run_python(FIXTURES / "ignore_sigint.py")
    stubborn.wait_for_output("ignoring SIGINT")
    code = stubborn.stop(timeout=1.0)
    assert code == -signal.SIGKILL
    assert stubborn.popen.poll() is not None


def test_probe_waits_fail_with_a_clear_message(probe):
    probe.subscribe("/nothing/here", SwarmState)
    with pytest.raises(TimeoutError, match="1 messages on /nothing/here"):
        probe.wait_for_messages("/nothing/here", timeout=0.3)


def test_every_child_is_gone_after_stop_all(graph):
    procs = [graph.run_python(TALKER) for _ in range(3)]
    wait_until(lambda: all("talker up" in p.output() for p in procs), 30, "three talkers up")
    graph.stop_all()
    assert all(p.popen.poll() is not None for p in procs)
