"""The main job end to end: scripts/sim_run.sh for a short simulated run, its bag checked with an
independent reader (Foxglove's mcap and mcap-ros2-support, not rosbags) and its metrics.json;
then scripts/replay.sh --replan on that bag.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
from collections import Counter
from statistics import median

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from arena_sim.model_profile import load_profile
from cyborg_test_common.graph_harness import ROOT, wait_until
from swarm_experiment.entanglement import close_episodes
from swarm_experiment.fit_model import PROFILE
from swarm_experiment.graph import SimExperiment, sim_graph

pytestmark = pytest.mark.graph

CONTRACT = [
    "/swarm/state",
    "/swarm/goal",
    "/swarm/goal_in_force",
    "/swarm/plans",
    "/swarm/stimulus",
    "/radio/applied",
    "/radio/status",
    "/arena/truth",
    "/arena/events",
    "/arena/markers",
    "/clock",
]
GOAL_TOPICS = ("/swarm/goal", "/swarm/goal_in_force")
MOVED = (1.0, 2.5)  # m, the goal the operator moves the leader to during the run
KEYS = [
    "algorithm",
    "seed",
    "cyborgs",
    "duration_s",
    "autonomy_leader",
    "autonomy_followers",
    "stimulated_time_followers_s",
    "pulses_total",
    "entanglements",
    "arrived_fraction",
    "leader_time_to_goal_s",
    "min_pair_distance_m",
    "overturns",
    "mocap_loss_s",
]


@pytest.mark.long
@pytest.mark.timeout(360)
def test_sim_run_records_every_contract_topic_and_reports(tmp_path):
    out = tmp_path / "run"
    # dense_obstacles and 45 s: enough contact for /arena/events to have something in it
    run = subprocess.Popen(
        [
            "bash",
            str(ROOT / "scripts/sim_run.sh"),
            "--duration",
            "45",
            "--seed",
            "2",
            "--arena",
            "dense_obstacles",
            "--out",
            str(out),
            "--quiet",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=os.environ.copy(),
        start_new_session=True,  # its nodes in its process group, all stopped with it
    )
    try:
        # an operator moves the goal during the run, once the recorder has states of it
        wait_until(
            lambda: any(f.stat().st_size > 300_000 for f in out.glob("bag/*.mcap")),
            150,
            "the run's bag growing",
        )
        moved = subprocess.run(
            ["bash", str(ROOT / "scripts/ros2_run.sh"), "cyborg_common", "goal", *map(str, MOVED)],
            capture_output=True,
            text=True,
            timeout=60,
            env=os.environ.copy(),
        )
        assert moved.returncode == 0 and "in force at the leader" in moved.stdout, moved.stdout
        stdout, stderr = run.communicate(timeout=220)
    finally:
        if run.poll() is None:  # a failed wait: Ctrl-C the whole graph, then kill what is left
            os.killpg(run.pid, signal.SIGINT)
            with contextlib.suppress(subprocess.TimeoutExpired):
                run.wait(timeout=30)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(run.pid, signal.SIGKILL)
    assert run.returncode == 0, stdout[-2000:] + stderr[-2000:]

    mcap_path = next((out / "bag").glob("*.mcap"))
    counts: Counter[str] = Counter()
    state = None
    state_stamps: list[int] = []  # ns, in the order the recorder got them
    newer_before: list[int] = []  # per stimulus: states newer than its own recorded before it
    stimulus_stamps: list[int] = []
    frame_numbers: list[int] = []
    states: list[tuple[float, list[float], list[float], list[bool]]] = []
    applied: list[tuple[float, int]] = []
    reporting: set[str] = set()  # the nodes whose statuses are on /diagnostics
    goals: dict[str, list[tuple[str, float, float]]] = {t: [] for t in GOAL_TOPICS}
    frames: set[str] = set()  # of /swarm/state
    with mcap_path.open("rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            stamp = getattr(getattr(decoded, "header", None), "stamp", None)
            if channel.topic == "/mocap/frame":
                frame_numbers.append(decoded.frame_number)
            elif channel.topic in goals:
                point = decoded.point
                goals[channel.topic].append((decoded.header.frame_id, point.x, point.y))
            elif channel.topic == "/swarm/state":
                state = decoded
                frames.add(decoded.header.frame_id)
                state_stamps.append(stamp.sec * 10**9 + stamp.nanosec)
                states.append(
                    (stamp.sec + stamp.nanosec * 1e-9, decoded.x, decoded.y, decoded.tracked)
                )
            elif channel.topic == "/diagnostics":
                reporting.update(status.name.split(": ")[0] for status in decoded.status)
            elif channel.topic == "/radio/applied":
                applied.append((stamp.sec + stamp.nanosec * 1e-9, decoded.cyborg_id))
            elif channel.topic == "/swarm/stimulus":
                ns = stamp.sec * 10**9 + stamp.nanosec
                stimulus_stamps.append(ns)
                newer_before.append(sum(1 for t in state_stamps[-20:] if t > ns))
    # each node calls itself what the graph (and so each launch file) calls it
    graph = sim_graph(SimExperiment(duration=45.0, seed=2, arena="dense_obstacles"))
    assert {n.name for n in graph} <= reporting, reporting
    missing = [t for t in CONTRACT if counts[t] == 0]
    assert not missing, f"empty or absent: {missing}; counts: {dict(counts)}"
    # one MocapFrame per 10 ms frame for 45 s: every frame recorded, numbered without a gap
    assert counts["/mocap/frame"] >= 4400 and frame_numbers == list(
        range(frame_numbers[0], frame_numbers[0] + len(frame_numbers))
    )
    assert not [t for t in counts if t.endswith("/pose")]  # no per-body topics besides
    assert len(state.id) == 20 and len(state.x) == 20 and sum(state.tracked) >= 18
    assert frames == {"arena"}  # the arena frame's name, not the mocap's "world"
    # the operator's goal is in the bag, and the leader's record of both goals it led to
    assert ("arena", *MOVED) in goals["/swarm/goal"], goals
    assert goals["/swarm/goal_in_force"] == [("arena", 3.0, 1.75), ("arena", *MOVED)], goals
    # each stimulus is decided on a state the bridge published, and on the newest the tracker
    # had: typically no more than one newer state (in flight to the tracker) reached the recorder
    # before it, and on a loaded machine a few (a round of 19 decisions takes a few frames); a
    # tracker on a timer or on an older state than its newest lags 10 or more frames behind
    # (those decided on states from before the recorder took /swarm/state are left out)
    decided = [t for t in stimulus_stamps if t >= state_stamps[0]]
    assert decided and set(decided) <= set(state_stamps)
    assert median(newer_before) <= 1, Counter(newer_before)
    assert sum(n <= 3 for n in newer_before) >= 0.9 * len(newer_before), Counter(newer_before)
    metrics = json.loads((out / "report" / "metrics.json").read_text())
    assert set(KEYS) <= set(metrics)
    assert metrics["algorithm"] == "tgi" and metrics["cyborgs"] == 20 and metrics["seed"] == 2
    assert 40 <= metrics["duration_s"] <= 45.0
    # judged against the goal in force at the end, and each goal listed with how the run did
    assert metrics["goal_region_m"] == [*MOVED, 0.4]
    table = (out / "report" / "report.md").read_text().split("## Goals")[1]
    assert "| 0.0 | (3.00, 1.75) |" in table and f"| ({MOVED[0]:.2f}, {MOVED[1]:.2f}) |" in table
    # the report counts entanglements as the batch does, from the run's positions alone, over
    # the run's 45 s (what was recorded while the graph stopped is not of the run)
    end = states[0][0] + 45.0 + 1e-9
    times, xs, ys, tracked = (
        np.array(v) for v in zip(*(s for s in states if s[0] <= end), strict=True)
    )
    pulses = [(t, i) for t, i in applied if t <= end]
    episodes = close_episodes(times, xs, ys, tracked.astype(bool), np.array(state.id), pulses)
    assert metrics["pulses_total"] == len(pulses) and len(pulses) <= counts["/radio/applied"]
    assert metrics["entanglements"] == len(episodes)
    for png in ("paths.png", "autonomy.png", "min_distance.png"):
        assert (out / "report" / png).stat().st_size > 10_000

    # the bag says what run it is, and a report of it alone reads that back
    metadata = yaml.safe_load((out / "bag" / "metadata.yaml").read_text())
    info = metadata["rosbag2_bagfile_information"]
    run = info["custom_data"]
    assert info["ros_distro"] == "jazzy"
    assert (run["algorithm"], run["seed"], run["arena"], run["cyborgs"]) == (
        "tgi",
        "2",
        "dense_obstacles",
        "20",
    )
    assert run["command"].startswith("sim_run --duration 45") and run["commit"] != "unknown"
    report = subprocess.run(
        ["bash", str(ROOT / "scripts/report.sh"), str(out / "bag"), "--out", str(tmp_path / "r2")],
        capture_output=True,
        text=True,
        timeout=120,
        env=os.environ.copy(),
    )
    assert report.returncode == 0, report.stderr[-2000:]
    again = json.loads((tmp_path / "r2" / "metrics.json").read_text())
    assert (again["algorithm"], again["seed"]) == ("tgi", 2)
    assert "None" not in (tmp_path / "r2" / "report.md").read_text()

    # the lab's fit of its insects from the bag: a profile every run command takes, and its page
    fit = subprocess.run(
        [
            "bash",
            str(ROOT / "scripts/fit_model.sh"),
            str(out / "bag"),
            "--out",
            str(tmp_path / "f"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=os.environ.copy(),
    )
    assert fit.returncode == 0, fit.stderr[-2000:]
    profile = load_profile(str(tmp_path / "f" / PROFILE))  # what --model reads
    page = (tmp_path / "f" / "fit.md").read_text()
    assert "arena dense_obstacles" in page and "nan" not in page.lower()
    assert all(math.isfinite(v) for v in profile.values())
    assert "`rest_bout_mean`" in page and (tmp_path / "f" / "fit.png").stat().st_size > 10_000
    assert "## Habituation, measured" in page and "| recent pulses | turned |" in page

    # replanning the recorded mocap: fresh bridge, planners, tracker and a dry-run radio decide anew
    r = subprocess.run(
        ["bash", str(ROOT / "scripts/replay.sh"), str(out / "bag"), "--replan", "--rate", "3"],
        capture_output=True,
        text=True,
        timeout=100,
        env=os.environ.copy(),
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    replan = out / "bag_replan"
    with next((replan / "bag").glob("*.mcap")).open("rb") as f:
        replanned = Counter(channel.topic for _, channel, _ in make_reader(f).iter_messages())
    # rounds of two planners (leader, swarm_planners) at 10 Hz over the 45 s: 900 if none is lost
    assert replanned["/swarm/state"] > 200 and replanned["/swarm/plans"] > 300, replanned
    assert replanned["/radio/applied"] > 0
    replan_metrics = json.loads((replan / "report" / "metrics.json").read_text())
    assert replan_metrics["cyborgs"] == 20 and replan_metrics["duration_s"] > 30
