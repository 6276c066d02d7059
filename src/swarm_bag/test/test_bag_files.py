"""swarm_bag's bag files without ROS: the split writer, read back by Foxglove's mcap (not
rosbags), and the reader on rosbag2 directories whose metadata.yaml is laid out as each
rosbag2 metadata version 4 to 9 writes it (rosbag2_storage's yaml.hpp: ``files`` from 5,
``custom_data`` from 6, ``type_description_hash`` from 7, ``ros_distro`` from 8, the offered QoS
as a YAML list with enum names instead of a string with numbers from 9).
"""

from __future__ import annotations

import errno
import functools
import json
import operator
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from cyborg_test_common.mcap_reading import complete_messages
from swarm_bag.bag import Bag, BagError
from swarm_bag.info import main as info_main
from swarm_bag.types import typestore
from swarm_bag.writer import BagWriter, WriterError

STRING = "std_msgs/msg/String"
T0 = 1_797_000_000 * 10**9  # ns
INFINITE = QosTime(9223372036, 854775807)
RELIABLE_10 = Qos(
    history=QosHistory.KEEP_LAST,
    depth=10,
    reliability=QosReliability.RELIABLE,
    durability=QosDurability.VOLATILE,
    deadline=INFINITE,
    lifespan=INFINITE,
    liveliness=QosLiveliness.AUTOMATIC,
    liveliness_lease_duration=INFINITE,
    avoid_ros_namespace_conventions=False,
)


def cdr(text: str) -> bytes:
    store = typestore()
    return bytes(store.serialize_cdr(store.types[STRING](data=text), STRING))


def write_bag(
    path: Path, max_duration_s: float, n: int = 50, dt_s: float = 0.1
) -> list[tuple[str, int, str]]:
    """``n`` messages on /a every ``dt_s``, and on /b from the 20th on; returns what was written."""
    writer = BagWriter(path, typestore(), max_duration_s)
    writer.add_topic("/a", STRING, [RELIABLE_10])
    written = []
    for i in range(n):
        if i == 20:
            writer.add_topic("/b", STRING)
        for topic in ("/a", "/b") if i >= 20 else ("/a",):
            stamp = T0 + round(i * dt_s * 1e9)
            writer.write(topic, stamp, cdr(f"{topic} {i}"))
            written.append((topic, stamp, f"{topic} {i}"))
    writer.close()
    return written


def read_with_mcap(path: Path) -> list[tuple[str, int, bytes]]:
    with path.open("rb") as f:
        return [
            (c.topic, m.log_time, m.data)
            for _, c, m in make_reader(f).iter_messages(log_time_order=True)
        ]


def test_a_split_bag_lists_every_file_and_each_file_stands_alone(tmp_path):
    written = write_bag(tmp_path / "run", max_duration_s=2.0)
    meta = yaml.safe_load((tmp_path / "run" / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"
    ]
    assert meta["relative_file_paths"] == ["run_0.mcap", "run_1.mcap", "run_2.mcap"]
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == [
        "metadata.yaml",
        "run_0.mcap",
        "run_1.mcap",
        "run_2.mcap",
    ]
    # a new file once a message is 2 s after the file's first: [0, 1.9], [2.0, 3.9], [4.0, 4.9] s
    assert [f["message_count"] for f in meta["files"]] == [20, 40, 20]
    assert [f["starting_time"]["nanoseconds_since_epoch"] - T0 for f in meta["files"]] == [
        0,
        2 * 10**9,
        4 * 10**9,
    ]
    assert meta["message_count"] == len(written) and meta["duration"]["nanoseconds"] == round(4.9e9)
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }
    assert counts == {"/a": 50, "/b": 30}

    # each file is a complete MCAP on its own, with its topics' schemas, in the right time span
    per_file = [read_with_mcap(tmp_path / "run" / f["path"]) for f in meta["files"]]
    assert [len(msgs) for msgs in per_file] == [20, 40, 20]
    assert functools.reduce(operator.iadd, per_file, []) == [
        (t, s, cdr(text)) for t, s, text in sorted(written, key=lambda w: w[1])
    ]

    # and the bag reads as one, in time order, with the offered QoS kept
    bag = Bag(tmp_path / "run")
    assert {t.name: t.count for t in bag.topics.values()} == counts
    assert bag.topics["/a"].offered_qos == (RELIABLE_10,) and bag.topics["/b"].offered_qos == ()
    assert bag.duration == pytest.approx(4.9)
    assert [(r.topic, r.timestamp, bag.deserialize(r).data) for r in bag.records()] == sorted(
        written, key=lambda w: w[1]
    )


def test_info_lists_the_files_of_a_split_bag(tmp_path, capsys):
    write_bag(tmp_path / "run", max_duration_s=2.0)
    info_main([str(tmp_path / "run")])
    out = capsys.readouterr().out
    assert "Files:      run_0.mcap, run_1.mcap, run_2.mcap" in out and "Messages:   80" in out
    assert "Duration:   4.900 s" in out


def test_without_a_maximum_the_bag_is_one_file(tmp_path):
    write_bag(tmp_path / "run", max_duration_s=0.0, n=200)
    meta = yaml.safe_load((tmp_path / "run" / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"
    ]
    assert meta["relative_file_paths"] == ["run_0.mcap"] and meta["message_count"] == 200 + 180


def test_the_writer_refuses_an_existing_directory_and_a_negative_maximum(tmp_path):
    (tmp_path / "there").mkdir()
    with pytest.raises(WriterError, match="exists"):
        BagWriter(tmp_path / "there", typestore())
    with pytest.raises(WriterError, match=">= 0"):
        BagWriter(tmp_path / "new", typestore(), -1.0)
    writer = BagWriter(tmp_path / "new", typestore())
    writer.add_topic("/a", STRING)
    with pytest.raises(WriterError, match="registered already"):
        writer.add_topic("/a", STRING)
    with pytest.raises(WriterError, match="not registered"):
        writer.write("/b", T0, cdr("unannounced"))
    writer.close()
    with pytest.raises(WriterError, match="closed"):
        writer.write("/a", T0, cdr("late"))


def test_a_killed_writer_leaves_the_finished_files_listed_and_the_current_one_readable(tmp_path):
    """What a SIGKILL leaves: the process stops between writes without closing anything."""
    writer = BagWriter(tmp_path / "run", typestore(), 1.0)
    writer.add_topic("/a", STRING)
    for i in range(27):  # 0.0 .. 2.6 s: files 0 and 1 finished, file 2 in progress
        writer.write("/a", T0 + i * 10**8, cdr(str(i)))
        if i % 3 == 0:
            writer.flush()
    meta = yaml.safe_load((tmp_path / "run" / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"
    ]
    assert (
        meta["relative_file_paths"] == ["run_0.mcap", "run_1.mcap"] and meta["message_count"] == 20
    )
    assert len(read_with_mcap(tmp_path / "run" / "run_1.mcap")) == 10
    assert (
        complete_messages(tmp_path / "run" / "run_2.mcap") == 5
    )  # 20..24, flushed after 24; 25 and 26 were never flushed
    assert [r.topic for r in Bag(tmp_path / "run").records()] == ["/a"] * 20


# -- rosbag2 metadata versions 4 to 9 -----------------------------------------------------------

# What a recorder sees of a publisher (graph QoS has no history or depth): as real bags hold it.
QOS_STRING_V4_TO_V8 = (
    "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n"
    "    sec: 9223372036\n    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n"
    "    nsec: 854775807\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 9223372036\n"
    "    nsec: 854775807\n  avoid_ros_namespace_conventions: false"
)
QOS_LIST_V9 = [
    {
        "history": "unknown",
        "depth": 0,
        "reliability": "reliable",
        "durability": "volatile",
        "deadline": {"sec": 9223372036, "nsec": 854775807},
        "lifespan": {"sec": 9223372036, "nsec": 854775807},
        "liveliness": "automatic",
        "liveliness_lease_duration": {"sec": 9223372036, "nsec": 854775807},
        "avoid_ros_namespace_conventions": False,
    }
]


def rosbag2_metadata(
    version: int, files: list[dict], topics: dict[str, int], type_hash: str
) -> dict:
    """metadata.yaml as rosbag2 of that version writes it (field order as in its yaml.hpp)."""
    start = min(f["starting_time"]["nanoseconds_since_epoch"] for f in files)
    end = max(
        f["starting_time"]["nanoseconds_since_epoch"] + f["duration"]["nanoseconds"] for f in files
    )
    topic_entries = []
    for name, count in topics.items():
        topic = {
            "name": name,
            "type": STRING,
            "serialization_format": "cdr",
            "offered_qos_profiles": QOS_LIST_V9 if version >= 9 else QOS_STRING_V4_TO_V8,
        }
        if version >= 7:
            topic["type_description_hash"] = type_hash
        topic_entries.append({"topic_metadata": topic, "message_count": count})
    info = {
        "version": version,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(topics.values()),
        "topics_with_message_count": topic_entries,
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f["path"] for f in files],
    }
    if version >= 5:
        info["files"] = files
    if version >= 6:
        info["custom_data"] = None
    if version >= 8:
        info["ros_distro"] = "jazzy" if version >= 9 else "iron"
    return {"rosbag2_bagfile_information": info}


@pytest.mark.parametrize("version", [4, 5, 6, 7, 8, 9])
def test_info_and_records_read_each_rosbag2_metadata_version(tmp_path, version):
    written = write_bag(tmp_path / "run", max_duration_s=2.0)
    ours = yaml.safe_load((tmp_path / "run" / "metadata.yaml").read_text())[
        "rosbag2_bagfile_information"
    ]
    type_hash = ours["topics_with_message_count"][0]["topic_metadata"]["type_description_hash"]
    # the files hold other QoS than the metadata now (keep last 10 for /a, none for /b): the
    # messages are still read (rosbags' own reader would yield none of them)
    (tmp_path / "run" / "metadata.yaml").write_text(
        yaml.safe_dump(
            rosbag2_metadata(version, ours["files"], {"/a": 50, "/b": 30}, type_hash),
            sort_keys=False,
        )
    )
    bag = Bag(tmp_path / "run")
    assert {t.name: (t.msgtype, t.count) for t in bag.topics.values()} == {
        "/a": (STRING, 50),
        "/b": (STRING, 30),
    }
    assert bag.topics["/a"].offered_qos == (
        RELIABLE_10._replace(history=QosHistory.UNKNOWN, depth=0),
    )
    assert bag.duration == pytest.approx(4.9)
    assert [bag.deserialize(r).data for r in bag.records(["/a"])] == [
        text for t, _, text in written if t == "/a"
    ]
    assert [bag.deserialize(r).data for r in bag.records(["/b"])] == [
        text for t, _, text in written if t == "/b"
    ]


def test_a_bag_whose_files_are_missing_or_of_a_future_version_is_a_clear_error(tmp_path):
    write_bag(tmp_path / "run", max_duration_s=2.0)
    meta_path = tmp_path / "run" / "metadata.yaml"
    meta = yaml.safe_load(meta_path.read_text())
    (tmp_path / "run" / "run_1.mcap").unlink()
    with pytest.raises(BagError, match=r"run_1.mcap"):
        Bag(tmp_path / "run")
    meta["rosbag2_bagfile_information"]["version"] = 10
    meta_path.write_text(yaml.safe_dump(meta))
    with pytest.raises(BagError, match="version 10"):
        Bag(tmp_path / "run")


def test_a_damaged_file_is_a_bag_error_never_a_short_read(tmp_path):
    # 32 bytes overwritten at 40 places across the file: inside chunks (zstd fails), in message
    # indexes (rosbags would skip the messages they index) or in data it does not need
    write_bag(tmp_path / "ok", max_duration_s=0.0, n=2000)
    name = "ok_0.mcap"
    size, total = (tmp_path / "ok" / name).stat().st_size, 3980
    assert sum(1 for _ in Bag(tmp_path / "ok").records()) == total
    outcomes = set()
    for k in range(1, 41):
        bag = tmp_path / f"damaged_{k}"
        shutil.copytree(tmp_path / "ok", bag)
        data = bytearray((bag / name).read_bytes())
        data[size * k // 41 : size * k // 41 + 32] = b"\xff" * 32
        (bag / name).write_bytes(data)
        try:
            assert sum(1 for _ in Bag(bag).records()) == total, k
            outcomes.add("all read")
        except BagError as exc:
            outcomes.add("damaged" if "is damaged" in str(exc) else "cannot read")
    assert "damaged" in outcomes  # (some of the 40 must hit a chunk or an index)


FULL_DISK = """
import json, os, sys
from pathlib import Path
sys.path[:0] = sys.argv[2:]
from swarm_bag.types import typestore
from swarm_bag.writer import BagWriter
store = typestore()
writer = BagWriter(Path(sys.argv[1]), store)
writer.add_topic("/a", "std_msgs/msg/String")
for i in range(2000):
    text = os.urandom(600).hex()   # incompressible: the 64 KiB limit comes after a few chunks
    msg = store.types["std_msgs/msg/String"](data=text)
    writer.write("/a", 10**18 + i * 10**7, bytes(store.serialize_cdr(msg, "std_msgs/msg/String")))
    if i % 20 == 19:
        writer.flush()
writer.close()
errno = writer.failed and writer.failed.errno
print(json.dumps({"count": writer.message_count, "lost": writer.lost, "errno": errno}))
"""


def test_a_failed_write_stops_the_bag_counts_every_lost_message_and_keeps_what_is_on_disk(tmp_path):
    """RLIMIT_FSIZE makes writes past 64 KiB fail with EFBIG, as a full disk fails them."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))

    r = subprocess.run(
        [sys.executable, "-c", FULL_DISK, str(tmp_path / "run"), *sys.path],
        capture_output=True,
        text=True,
        timeout=60,
        preexec_fn=limit,
    )
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["errno"] == errno.EFBIG and 0 < result["count"] < 2000
    assert result["count"] + result["lost"] == 2000
    assert complete_messages(tmp_path / "run" / "run_0.mcap") == result["count"]
    assert not (tmp_path / "run" / "metadata.yaml").exists()  # no file was finished
