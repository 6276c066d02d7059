"""swarm_bag's recorder, player, info and reindex with real processes and real MCAP files, read
back by independent readers (Foxglove's mcap and mcap-ros2-support; rosbags for a reindexed
directory's metadata).
"""

from __future__ import annotations

import re
import shutil
import signal
import subprocess
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from cyborg_common.ros.qos import RELIABLE
from cyborg_msgs.msg import SwarmState
from cyborg_test_common import FIXTURES
from cyborg_test_common.graph_harness import ROS2_RUN, wait_until
from cyborg_test_common.mcap_reading import complete_messages
from swarm_bag.bag import Bag
from swarm_bag.types import typestore

pytestmark = pytest.mark.graph
TALKER = FIXTURES / "talker.py"


def mcap_file(bag: Path) -> Path:
    return next(bag.glob("*.mcap"))


def read_independently(path: Path) -> list:
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        return [
            (channel.topic, decoded) for _, channel, _, decoded in reader.iter_decoded_messages()
        ]


def record(graph, out: Path, *topics: str):
    return graph.run("swarm_bag", "record", *(topics or ("-a",)), "-o", str(out), "--flush", "0.5")


def talk_until_recorded(graph, probe, count: int, *args: str):
    """Start the talker, wait until the recorder subscribes to it, then for ``count`` more
    messages."""
    talker = graph.run_python(TALKER, *args)
    probe.wait_for_subscribers("/swarm/state", 2)  # the probe and the recorder
    received = probe.wait_for_messages("/swarm/state", 1)
    probe.wait_for_messages("/swarm/state", len(received) + count)
    return talker


def test_sigint_closes_the_bag_for_independent_readers(graph, probe, tmp_path):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    rec = record(graph, tmp_path / "bag")
    rec.wait_for_output("recording")
    talk_until_recorded(graph, probe, 60, "--ros-args", "-p", "rate:=50.0")
    assert rec.stop() == 0
    assert (tmp_path / "bag" / "metadata.yaml").exists()
    messages = [
        m for topic, m in read_independently(mcap_file(tmp_path / "bag")) if topic == "/swarm/state"
    ]
    assert len(messages) >= 20 and len(messages[-1].x) == 20
    meta = (tmp_path / "bag" / "metadata.yaml").read_text()
    assert (
        "version: 9" in meta
        and "offered_qos_profiles" in meta
        and "cyborg_msgs/msg/SwarmState" in meta
    )


def test_max_bag_duration_splits_the_recording_into_files_each_readable_alone(
    graph, probe, tmp_path
):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    rec = graph.run("swarm_bag", "record", "/swarm/state", "-o", str(tmp_path / "bag"), "-d", "1")
    rec.wait_for_output("recording")
    talk_until_recorded(graph, probe, 130, "--ros-args", "-p", "rate:=50.0")  # 2.6 s: three files
    assert rec.stop() == 0
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"
    ]
    files = meta["relative_file_paths"]
    assert len(files) >= 3 and files == [f"bag_{k}.mcap" for k in range(len(files))]
    per_file = [
        [m for topic, m in read_independently(tmp_path / "bag" / name) if topic == "/swarm/state"]
        for name in files
    ]
    assert all(per_file) and sum(map(len, per_file)) == meta["message_count"]
    spans = [f["duration"]["nanoseconds"] for f in meta["files"]]
    assert all(span < 1e9 for span in spans)  # no file holds more than 1 s of recording
    assert "file(s)" in rec.output()


def test_after_sigkill_the_mcap_is_readable_up_to_the_last_complete_chunk(graph, probe, tmp_path):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    rec = record(graph, tmp_path / "bag", "/swarm/state")
    rec.wait_for_output("recording")
    talk_until_recorded(
        graph, probe, 100, "--ros-args", "-p", "rate:=50.0"
    )  # 2 s: three flushed chunks
    rec.signal(signal.SIGKILL)
    rec.wait(timeout=10)
    bag = tmp_path / "bag"
    assert not (bag / "metadata.yaml").exists()
    flushed = complete_messages(mcap_file(bag))
    assert flushed >= 25
    lone = tmp_path / "cut.mcap"
    shutil.copy(mcap_file(bag), lone)

    # swarm_bag reads the cut recording, as a directory and as a lone file, to its last record
    for path in (bag, lone):
        info = swarm_bag("info", str(path))
        assert info.returncode == 0 and "Unfinished" in info.stdout, info.stderr
        assert re.search(rf"/swarm/state\s+cyborg_msgs/msg/SwarmState\s+{flushed}\b", info.stdout)
        states = [Bag(path).deserialize(r) for r in Bag(path).records(["/swarm/state"])]
        assert len(states) == flushed and all(len(s.x) == 20 for s in states)

    # reindex makes it a complete rosbag2 bag that an independent reader (rosbags) opens whole
    done = swarm_bag("reindex", str(bag))
    assert done.returncode == 0 and f"{flushed} messages" in done.stdout, done.stderr
    assert (bag / "metadata.yaml").exists() and list(bag.glob("*.mcap.unindexed"))
    with AnyReader([bag], default_typestore=typestore()) as reader:
        seqs = [
            reader.deserialize(raw, c.msgtype).header.frame_id
            for c, _, raw in reader.messages()
            if c.topic == "/swarm/state"
        ]
    assert len(seqs) == flushed and seqs == sorted(seqs, key=lambda s: int(s[3:]))
    with mcap_file(bag).open("rb") as f:  # and Foxglove's reader finds the summary
        assert make_reader(f).get_summary().statistics.message_count == flushed
    assert len(read_independently(mcap_file(bag))) == flushed
    assert "Unfinished" not in swarm_bag("info", str(bag)).stdout


def swarm_bag(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["bash", str(ROS2_RUN), "swarm_bag", *args], capture_output=True, text=True, timeout=60
    )


def test_a_full_disk_costs_messages_not_the_recorder(graph, probe, tmp_path):
    """A file-size limit (RLIMIT_FSIZE: writes beyond it fail with EFBIG, as on a full disk)."""
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    rec = graph.start_command(
        [
            "bash",
            "-c",
            f'ulimit -f 48 && exec bash "{ROS2_RUN}" swarm_bag record /swarm/state '
            f'-o "{tmp_path / "bag"}" --flush 0.2',
        ],
        "record_limited",
    )
    rec.wait_for_output("recording")
    talk_until_recorded(graph, probe, 10, "--ros-args", "-p", "rate:=50.0")
    rec.wait_for_output("cannot write to the bag", timeout=60)
    probe.wait_for_messages(
        "/swarm/state", len(probe.received["/swarm/state"]) + 50
    )  # it goes on receiving
    assert rec.popen.poll() is None, "the recorder died"
    assert rec.stop() == 0
    assert "lost to write errors" in rec.output() and "Traceback" not in rec.output()
    assert complete_messages(mcap_file(tmp_path / "bag")) >= 10  # what reached the disk is readable


def test_record_play_record_gives_the_same_messages(graph, probe, tmp_path):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    first = record(graph, tmp_path / "a", "/swarm/state")
    first.wait_for_output("recording")
    talker = talk_until_recorded(graph, probe, 40, "--ros-args", "-p", "rate:=20.0")
    talker.stop()
    wait_until(lambda: first.stop() == 0, 20, "the first recorder closed")
    original = [bytes(m.data) for m in _raw(tmp_path / "a")]
    second = record(graph, tmp_path / "b", "/swarm/state")
    second.wait_for_output("recording")
    play = graph.run(
        "swarm_bag", "play", str(tmp_path / "a"), "--rate", "2.0", "--wait-for-subscribers", "2"
    )
    assert play.wait(timeout=60) == 0, play.output()
    wait_until(lambda: second.stop() == 0, 20, "the second recorder closed")
    replayed = [bytes(m.data) for m in _raw(tmp_path / "b")]
    assert len(replayed) == len(original), (len(replayed), len(original))
    assert replayed == original  # byte for byte, in order


def _raw(bag: Path):
    with mcap_file(bag).open("rb") as f:
        return [message for _, _, message in make_reader(f).iter_messages()]


def test_info_and_play_read_a_lone_mcap_and_refuse_what_they_cannot_read(graph, probe, tmp_path):
    probe.subscribe("/swarm/state", SwarmState, RELIABLE)
    rec = record(graph, tmp_path / "bag", "/swarm/state")
    rec.wait_for_output("recording")
    talk_until_recorded(graph, probe, 10)
    assert rec.stop() == 0
    lone = tmp_path / "lone.mcap"
    shutil.copy(mcap_file(tmp_path / "bag"), lone)
    info = subprocess.run(
        ["bash", str(ROS2_RUN), "swarm_bag", "info", str(lone)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert (
        info.returncode == 0
        and "/swarm/state" in info.stdout
        and "cyborg_msgs/msg/SwarmState" in info.stdout
    )
    stamps = [m.log_time for m in _raw(tmp_path / "bag")]
    shown = float(info.stdout.split("Duration:")[1].split()[0])
    assert shown == pytest.approx((max(stamps) - min(stamps)) * 1e-9, abs=1e-3) and shown > 0
    (tmp_path / "junk.mcap").write_bytes(b"not an mcap at all")
    for args in (
        ["info", str(tmp_path / "junk.mcap")],
        ["info", str(tmp_path / "nothing")],
        ["play", str(tmp_path / "junk.mcap")],
        ["play", str(lone), "--topics", "/no/such"],
    ):
        r = subprocess.run(
            ["bash", str(ROS2_RUN), "swarm_bag", *args], capture_output=True, text=True, timeout=60
        )
        assert r.returncode == 3 and "Traceback" not in r.stderr, (args, r.stderr)
    play = graph.run("swarm_bag", "play", str(lone), "--rate", "5.0")
    assert play.wait(timeout=60) == 0 and "messages published" in play.output()


def test_recorder_refuses_an_existing_output(graph, tmp_path):
    (tmp_path / "bag").mkdir()
    rec = record(graph, tmp_path / "bag")
    assert rec.wait(timeout=30) == 2 and "exists already" in rec.output()
