"""Experiments in namespaces, real node processes
over real DDS: two side by side in one ROS domain, neither seeing the other's stimuli, states or
clock; and sim_run --namespace, whose bag reports and replans in that namespace."""

from __future__ import annotations

import json
import subprocess

import pytest
from diagnostic_msgs.msg import DiagnosticArray

from cyborg_common.ros.heartbeat import HEARTBEAT, status_name
from cyborg_common.ros.qos import RELIABLE
from cyborg_common.stamps import seconds
from cyborg_common.topics import APPLIED, DIAGNOSTICS, STATE, STIMULUS, resolved
from cyborg_msgs.msg import Stimulus, SwarmState
from cyborg_test_common.graph_harness import ROOT, wait_until
from swarm_bag.bag import Bag
from swarm_experiment.graph import SimExperiment, in_namespace, sim_graph
from swarm_experiment.sim_run import free_udp_ports

pytestmark = pytest.mark.graph
SIZES = {"/exp1": 3, "/exp2": 5}  # cyborgs: ids 3 and 4 exist in /exp2 only


def test_two_experiments_in_one_domain_do_not_see_each_other(graph, probe):
    ports = free_udp_ports(2 * len(SIZES))
    applied = {ns: probe.subscribe(resolved(APPLIED, ns), Stimulus, RELIABLE) for ns in SIZES}
    states = {ns: probe.subscribe(resolved(STATE, ns), SwarmState, RELIABLE) for ns in SIZES}
    root_applied = probe.subscribe(resolved(APPLIED), Stimulus, RELIABLE)
    diagnostics = probe.subscribe(DIAGNOSTICS, DiagnosticArray, RELIABLE)

    def diagnosed(ns: str) -> bool:  # the shared /diagnostics names each experiment's statuses
        names = {status.name for arr in list(diagnostics) for status in arr.status}
        node = ns.lstrip("/")
        expected = (f"{node}/mocap_bridge", "cyborg00"), (f"{node}/stim_tracker", HEARTBEAT)
        return {status_name(*name) for name in expected} <= names

    for k, (ns, size) in enumerate(SIZES.items()):
        exp = SimExperiment(algorithm="individual", cyborgs=size, duration=600.0)
        graph.start_all(in_namespace(sim_graph(exp, None, *ports[2 * k : 2 * k + 2]), ns), 60)

    wait_until(
        lambda: (
            any(m.cyborg_id >= 3 for m in list(applied["/exp2"]))
            and len(applied["/exp1"]) >= 5
            and all(len(states[ns]) >= 20 for ns in SIZES)  # the probe can match a bridge late
            and all(diagnosed(ns) for ns in SIZES)
        ),
        90,
        "stimuli applied, states and diagnostics seen in both experiments (in /exp2 to a cyborg "
        "/exp1 does not have)",
    )
    assert all(m.cyborg_id < SIZES["/exp1"] for m in applied["/exp1"])
    assert not root_applied  # nothing leaked out of the namespaces
    for ns, size in SIZES.items():
        got = list(states[ns])
        assert got and all(len(s.id) == size for s in got), ns
        # each bridge runs on its own world's clock: the two started seconds apart, so a state
        # stamped from the other's /clock would step back
        stamps = [seconds(s.header.stamp) for s in got]
        assert stamps == sorted(stamps), ns
        # each experiment's stimuli go to its own radio only
        topic = resolved(STIMULUS, ns)
        assert probe.node.count_publishers(topic) == 1 and probe.node.count_subscribers(topic) == 1


@pytest.mark.long
def test_sim_run_in_a_namespace_records_reports_and_replans_there(tmp_path):
    out = tmp_path / "run"
    run = [
        "--namespace",
        "/exp3",
        "--cyborgs",
        "4",
        "--arena",
        "random:4",  # its goal is not the paper arena's, the default of the planners' config
        "--duration",
        "20",
        "--rate",
        "4",
        "--quiet",
        "--out",
        str(out),
    ]
    sim_run = ["bash", str(ROOT / "scripts/sim_run.sh"), *run]
    r = subprocess.run(sim_run, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    topics = Bag(out / "bag").topics
    assert topics["/exp3/swarm/state"].count > 50 and topics["/exp3/radio/applied"].count > 0
    # its own topics only, and the diagnostics every experiment shares
    assert all(t.startswith("/exp3/") for t in topics if t != DIAGNOSTICS), sorted(topics)
    assert topics[DIAGNOSTICS].count > 0
    metrics = json.loads((out / "report" / "metrics.json").read_text())
    assert metrics["cyborgs"] == 4 and metrics["pulses_total"] > 0
    goal = SimExperiment(arena="random:4").goal
    assert metrics["goal_region_m"] == list(goal)
    # reported from the bag alone: the run's own goal region, as its bag says it
    alone = tmp_path / "alone"
    r = subprocess.run(
        ["bash", str(ROOT / "scripts/report.sh"), str(out / "bag"), "--out", str(alone)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads((alone / "metrics.json").read_text()) == metrics

    replan = tmp_path / "replan"
    r = subprocess.run(
        [
            "bash",
            str(ROOT / "scripts/replay.sh"),
            str(out / "bag"),
            "--replan",
            "--rate",
            "4",
            "--out",
            str(replan),
        ],
        capture_output=True,
        text=True,
        timeout=180,
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    replanned = Bag(replan / "bag").topics
    assert replanned["/exp3/swarm/state"].count > 20 and replanned["/exp3/swarm/plans"].count > 0
    # the run's swarm and goal, not config/'s 20 cyborgs and the paper arena's goal
    replan_metrics = json.loads((replan / "report" / "metrics.json").read_text())
    assert replan_metrics["cyborgs"] == 4 and replan_metrics["goal_region_m"] == list(goal)
