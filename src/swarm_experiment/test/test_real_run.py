"""scripts/real_run.sh refuses to start unless the mocap feed is live and the radio's safety
limits load; a run it records replans with scripts/replay.sh --replan.
"""

from __future__ import annotations

import json
import os
import subprocess

import pytest
import yaml

from cyborg_test_common.graph_harness import ROOT, dry_run_radio, radio_params
from cyborg_test_common.mocap_feed import MocapFeed
from swarm_bag.bag import Bag
from swarm_experiment.sim_run import free_udp_port

pytestmark = pytest.mark.graph


def real_run(tmp_path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(ROOT / "scripts/real_run.sh"), "--out", str(tmp_path / "run"), *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=os.environ.copy(),
    )


def test_refuses_without_a_live_mocap_feed(tmp_path):
    r = real_run(tmp_path, "--duration", "1")
    assert r.returncode == 1
    assert "DEAD /vrpn_mocap/cyborg00/pose" in r.stdout and "would not track" in r.stderr
    assert not (tmp_path / "run" / "logs" / "radio.log").exists()  # nothing was started


def test_bodies_named_otherwise_are_named_with_what_the_swarm_expects(tmp_path, probe):
    feed = MocapFeed(probe, "/vrpn_mocap/{body}/pose", body_name_format="roach{id:02d}")
    try:
        r = real_run(tmp_path, "--duration", "1")
    finally:
        feed.close()
    assert r.returncode == 1
    first = r.stdout.splitlines()[0]
    assert "/vrpn_mocap/cyborg00/pose" in first and "up to 10 s" in first and "2 s" in first
    dead = next(line for line in r.stdout.splitlines() if line.startswith("DEAD"))
    assert "no pose of the leader in 10" in dead
    assert "on PoseStamped topics /vrpn_mocap/{body}/pose: roach00, roach01" in dead
    assert "expected cyborg00" in dead and "swarm.body_name_format 'cyborg{id:02d}'" in dead
    assert dead.endswith("closest to cyborg00: roach00")


def test_refuses_radio_limits_above_2_5_volts_even_with_a_live_feed(tmp_path, probe):
    radio = dry_run_radio(tmp_path, max_amplitude=3.0)
    feed = MocapFeed(probe, "/vrpn_mocap/{body}/pose")
    try:
        r = real_run(tmp_path, "--radio-params", str(radio), "--duration", "1")
    finally:
        feed.close()
    assert r.returncode == 1
    assert "OK   /vrpn_mocap/cyborg00/pose: the leader's poses accepted" in r.stdout
    assert "never raised above 2.5 V" in r.stderr and "radio refused to start" in r.stderr
    assert not (tmp_path / "run" / "logs" / "mocap_bridge.log").exists()  # nothing else was started


@pytest.mark.parametrize("transport", ["serial", "udp"])
def test_no_run_starts_without_its_radio_even_with_a_live_feed(tmp_path, probe, transport):
    if transport == "serial":  # no dongle plugged in
        radio = radio_params(tmp_path, transport="serial", serial={"port": str(tmp_path / "tty")})
        why = f"cannot open {tmp_path / 'tty'}"
    else:  # the transport opens, but no base station answers
        udp = {"remote_port": free_udp_port(), "local_port": 0}
        radio = radio_params(tmp_path, transport="udp", udp=udp)
        why = "no radio link within 2 s"
    feed = MocapFeed(probe, "/vrpn_mocap/{body}/pose")
    try:
        r = real_run(
            tmp_path, "--radio-params", str(radio), "--radio-timeout", "2", "--duration", "5"
        )
    finally:
        feed.close()
    assert r.returncode == 1, r.stdout[-2000:] + r.stderr[-2000:]
    assert "no radio link within 2 s" in r.stderr and why in r.stderr
    assert "running" not in r.stdout  # nothing else was started, nothing recorded or reported
    run = tmp_path / "run"
    assert not (run / "logs" / "mocap_bridge.log").exists() and not (run / "bag").exists()
    assert not (run / "report").exists()


def test_a_feed_in_another_frame_is_refused_naming_it_until_the_frame_is_configured(
    tmp_path, probe
):
    radio = dry_run_radio(tmp_path)
    feed = MocapFeed(probe, "/vrpn_mocap/{body}/pose", frame_id="map")  # ros2-vicon-receiver's
    mocap = tmp_path / "mocap.yaml"
    try:
        r = real_run(tmp_path, "--radio-params", str(radio), "--duration", "1")
        assert r.returncode == 1, r.stdout + r.stderr
        assert "DROPPED /vrpn_mocap/cyborg00/pose" in r.stdout and "wrong_frame" in r.stdout
        assert "frame_id 'map'" in r.stdout and "would not track" in r.stderr
        assert not (tmp_path / "run" / "logs" / "backpack_radio.log").exists()
        vrpn = yaml.safe_load((ROOT / "config/mocap_vrpn.yaml").read_text())
        vrpn["mocap_bridge"]["ros__parameters"]["frame_id"] = "map"
        mocap.write_text(yaml.safe_dump(vrpn))
        r = real_run(
            tmp_path, "--radio-params", str(radio), "--mocap-params", str(mocap), "--duration", "2"
        )
    finally:
        feed.close()
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "OK   /vrpn_mocap/cyborg00/pose" in r.stdout


@pytest.mark.long
def test_runs_records_in_split_files_reports_and_replans_with_its_own_mocap(tmp_path, probe):
    radio = dry_run_radio(tmp_path)
    feed = MocapFeed(probe, "/vrpn_mocap/{body}/pose")
    try:
        r = real_run(
            tmp_path, "--radio-params", str(radio), "--duration", "6", "--max-bag-duration", "2"
        )
    finally:
        feed.close()
    assert r.returncode == 0, r.stderr
    bag = tmp_path / "run" / "bag"
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(meta["relative_file_paths"]) >= 2 and all(
        (bag / p).exists() for p in meta["relative_file_paths"]
    )
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }
    assert (
        counts["/swarm/state"] > 20
        and counts["/vrpn_mocap/cyborg00/pose"] > 100
        and counts["/swarm/plans"] > 0
    )
    metrics = json.loads((tmp_path / "run" / "report" / "metrics.json").read_text())
    assert metrics["cyborgs"] == 20 and metrics["algorithm"] == "tgi"
    assert "report: " in r.stdout

    # the bag carries the run's mocap parameters (its vrpn topics), so it replans without them
    assert yaml.safe_load(Bag(bag).custom_data["mocap_parameters"])["mocap_bridge"]
    replan = tmp_path / "replan"
    r = subprocess.run(
        ["bash", str(ROOT / "scripts/replay.sh"), str(bag), "--replan", "--out", str(replan)],
        capture_output=True,
        text=True,
        timeout=120,
        env=os.environ.copy(),
    )
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "replanning" in r.stdout and "with tgi" in r.stdout
    replanned = Bag(replan / "bag").topics
    assert replanned["/swarm/state"].count > 20 and replanned["/swarm/plans"].count > 0
    assert "vrpn_mocap" in (replan / "mocap_params.yaml").read_text()
