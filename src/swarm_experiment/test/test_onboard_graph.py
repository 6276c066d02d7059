"""Onboard sensing over real DDS: arena_sim's emulated IMU and
UWB, the onboard localiser, and the planners and tracker on its state instead of the mocap's;
then ``sim_run.sh --sensing onboard`` end to end, its bag holding the sensor topics and its
report the localisers' error."""

from __future__ import annotations

import json
import subprocess

import pytest

from cyborg_common.ros.qos import RELIABLE
from cyborg_common.topics import APPLIED, ONBOARD_STATE, STATE, resolved
from cyborg_msgs.msg import Stimulus, SwarmState
from cyborg_test_common.graph_harness import ROOT, wait_until
from swarm_bag.bag import Bag
from swarm_experiment.graph import SimExperiment, sim_graph
from swarm_experiment.sim_run import free_udp_ports

pytestmark = pytest.mark.graph
CYBORGS = 6


def test_the_control_chain_takes_the_onboard_state(graph, probe):
    onboard = probe.subscribe(resolved(ONBOARD_STATE), SwarmState, RELIABLE)
    applied = probe.subscribe(resolved(APPLIED), Stimulus, RELIABLE)
    exp = SimExperiment(algorithm="tgi", cyborgs=CYBORGS, duration=600.0, sensing="onboard")
    graph.start_all(sim_graph(exp, None, *free_udp_ports(2)), 60)
    wait_until(
        lambda: any(sum(s.tracked) == CYBORGS for s in list(onboard)),
        60,
        "every cyborg localised onboard",
    )
    # planners, leader and tracker read onboard/state (and this probe; each subscription is
    # discovered on its own, so on a loaded machine the last may be seen after the first estimates);
    # nothing of the control chain reads the mocap's /swarm/state any more
    wait_until(
        lambda: probe.node.count_subscribers(resolved(ONBOARD_STATE)) == 4,
        30,
        "planners, leader, tracker and the probe on onboard/state",
    )
    assert probe.node.count_subscribers(resolved(STATE)) == 0
    wait_until(lambda: len(applied) >= 3, 60, "stimuli applied on the onboard estimates")


def test_sim_run_onboard_records_the_sensors_and_reports_the_localisers_error(tmp_path):
    out = tmp_path / "run"
    run = ["--sensing", "onboard", "--cyborgs", str(CYBORGS), "--duration", "30", "--rate", "3"]
    r = subprocess.run(
        ["bash", str(ROOT / "scripts/sim_run.sh"), *run, "--quiet", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    bag = Bag(out / "bag")
    topics = {name: t.count for name, t in bag.topics.items()}
    # 20 Hz IMU per backpack and 2 Hz ranging rounds, over 30 s (the world starts once recorded)
    assert topics["/imu/cyborg00"] > 300, topics
    assert topics["/imu/step_speeds"] > 300 and topics["/uwb/ranges"] > 30, topics
    assert topics["/onboard/state"] > 300 and topics["/swarm/state"] > 300, topics
    assert bag.custom_data["sensing"] == "onboard"
    metrics = json.loads((out / "report" / "metrics.json").read_text())
    assert 0 < metrics["position_error_mean_m"] < 0.2 and metrics["onboard_tracked"] > 0.8
