"""Bags rosbag2 itself wrote (cyborg_test_common's fixtures/rosbag2, from its repository's test
resources): read by swarm_bag info, played by swarm_bag play, reported or refused with the reason
by report, and reindexed."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader
from std_msgs.msg import String

from cyborg_test_common import FIXTURES
from cyborg_test_common.graph_harness import ROOT, ROS2_RUN
from swarm_bag.bag import Bag
from swarm_bag.types import typestore

ROSBAG2 = FIXTURES / "rosbag2"
WITH_METADATA = [
    "mcap_talker",
    "sqlite3_talker",
    "mcap_bag_with_topics_and_service_events",
    "mcap_cdr_test",
]


def run(*argv: str, timeout: float = 90) -> subprocess.CompletedProcess:
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout)


def listed_counts(bag: Path) -> dict[str, int]:
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }


@pytest.mark.parametrize("name", WITH_METADATA)
def test_info_lists_every_topic_and_every_message_is_read(name):
    bag = ROSBAG2 / name
    counts = listed_counts(bag)
    info = run("bash", str(ROS2_RUN), "swarm_bag", "info", str(bag))
    assert info.returncode == 0, info.stderr
    for topic, count in counts.items():
        assert re.search(rf"^\s+{re.escape(topic)}\s+\S+\s+{count}$", info.stdout, re.M), topic
    read = Bag(bag)
    assert sum(1 for _ in read.records()) == sum(counts.values())


@pytest.mark.graph
def test_play_delivers_every_message_before_it_exits(probe):
    received = probe.subscribe("/topic", String, 10)
    play = run(
        "bash",
        str(ROS2_RUN),
        "swarm_bag",
        "play",
        str(ROSBAG2 / "mcap_talker"),
        "--topics",
        "/topic",
        "--wait-for-subscribers",
        "1",
        "--rate",
        "4",
    )
    assert play.returncode == 0, play.stderr
    assert "10 messages published" in play.stdout
    # play waited for the acknowledgements: all ten are here when it has exited
    assert [m.data for m in received] == [f"Hello, world! {k}" for k in range(10)]


@pytest.mark.graph
def test_play_skips_what_it_cannot_publish_and_says_so():
    talker = run("bash", str(ROS2_RUN), "swarm_bag", "play", str(ROSBAG2 / "sqlite3_talker"))
    # /parameter_events has no message: left out; /rosout and /topic play
    assert talker.returncode == 0 and "20 messages published" in talker.stdout, talker.stderr
    events = run(
        "bash", str(ROS2_RUN), "swarm_bag", "play", str(ROSBAG2 / "mcap_cdr_test")
    )  # only test_msgs types, which this machine lacks
    assert events.returncode == 3 and "Traceback" not in events.stderr
    assert "skipping /array_topic (test_msgs/msg/Arrays): its type is not installed" in (
        events.stderr
    )
    assert "nothing to play" in events.stderr


def test_report_says_why_a_bag_without_a_swarm_cannot_be_reported(tmp_path):
    r = run(
        "bash",
        str(ROOT / "scripts" / "report.sh"),
        str(ROSBAG2 / "mcap_talker"),
        "--out",
        str(tmp_path / "report"),
    )
    assert r.returncode == 3 and "has no messages on /swarm/state" in r.stderr
    assert "Traceback" not in r.stderr


def test_reindex_completes_rosbag2s_own_reindex_case(tmp_path):
    bag = tmp_path / "multiple_files"
    shutil.copytree(ROSBAG2 / "mcap_multiple_files", bag)
    assert Bag(bag).unfinished  # no metadata.yaml: read file by file
    done = run("bash", str(ROS2_RUN), "swarm_bag", "reindex", str(bag))
    assert done.returncode == 0, done.stderr
    counts = listed_counts(bag)
    assert counts == {"/chatter": Bag(bag).topics["/chatter"].count} and counts["/chatter"] > 0
    with AnyReader([bag], default_typestore=typestore()) as reader:  # an independent reader
        assert sum(1 for _ in reader.messages()) == counts["/chatter"]


@pytest.mark.parametrize("storage", ["SQLITE3", "MCAP"])
@pytest.mark.parametrize("mode", ["FILE", "MESSAGE"])
def test_compressed_bags_are_decompressed_whichever_the_mode(tmp_path, storage, mode):
    """rosbag2 compresses per file or per message (zstd); no committed rosbag2 resource has a
    compressed bag that fits here, so these are written by rosbags' writer, another
    implementation of the format than ours."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

    store = typestore()
    path = tmp_path / f"{storage}_{mode}"
    writer = Writer(path, version=9, storage_plugin=StoragePlugin[storage])
    writer.set_compression(CompressionMode[mode], CompressionFormat.ZSTD)
    with writer:
        conn = writer.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        for k in range(5):
            msg = store.types["std_msgs/msg/String"](data=f"hello {k}")
            writer.write(conn, 1_000_000 * k, store.serialize_cdr(msg, "std_msgs/msg/String"))
    bag = Bag(path)
    assert [bag.deserialize(r).data for r in bag.records()] == [f"hello {k}" for k in range(5)]
    info = run("bash", str(ROS2_RUN), "swarm_bag", "info", str(path))
    assert info.returncode == 0, info.stderr
    assert re.search(r"/chatter\s+\S+\s+5$", info.stdout, re.M), info.stdout
