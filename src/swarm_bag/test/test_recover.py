"""swarm_bag's recovery of recordings cut short: an MCAP file without its summary read to its last
complete record, and reindex (pure: files written here, no ROS graph; the SIGKILLed recorder is in
test_bags.py)."""

from __future__ import annotations

import shutil

import pytest
import yaml
from mcap.reader import make_reader

from swarm_bag.bag import Bag, BagError
from swarm_bag.recover import has_summary, reindex, scan
from swarm_bag.types import typestore
from swarm_bag.writer import BagWriter

STRING = "std_msgs/msg/String"


def cut_bag(tmp_path, flushed: int, unflushed: int):
    """A bag directory as a SIGKILL leaves it: ``flushed`` messages in closed chunks, then
    ``unflushed`` that never reached the disk; a copy of the open file is taken before close."""
    store = typestore()
    writer = BagWriter(tmp_path / "live", store)
    writer.add_topic("/chatter", STRING)
    for k in range(flushed + unflushed):
        data = store.serialize_cdr(store.types[STRING](data=f"m{k}"), STRING)
        writer.write("/chatter", 1_000_000_000 + k * 10_000_000, data)
        if k == flushed - 1:
            writer.flush()
    cut = tmp_path / "cut"
    cut.mkdir()
    shutil.copy(tmp_path / "live" / "live_0.mcap", cut / "cut_0.mcap")
    writer.close()
    return cut


def test_a_file_without_summary_is_read_to_its_last_complete_record(tmp_path):
    cut = cut_bag(tmp_path, flushed=30, unflushed=7)
    assert not has_summary(cut / "cut_0.mcap")
    scanned = scan(cut / "cut_0.mcap")
    assert scanned.is_mcap and not scanned.complete and scanned.message_count == 30
    for path in (cut, cut / "cut_0.mcap"):
        bag = Bag(path)
        assert bag.unfinished and bag.topics["/chatter"].count == 30
        assert bag.duration == pytest.approx(0.29)
        texts = [bag.deserialize(r).data for r in bag.records()]
        assert texts == [f"m{k}" for k in range(30)]


def test_reindex_makes_a_complete_bag_and_keeps_the_original(tmp_path):
    cut = cut_bag(tmp_path, flushed=12, unflushed=3)
    original = (cut / "cut_0.mcap").read_bytes()
    meta = yaml.safe_load(reindex(cut, typestore()).read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["message_count"] == 12
    topic = meta["topics_with_message_count"][0]
    assert topic["message_count"] == 12 and topic["topic_metadata"]["type"] == STRING
    assert topic["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
    assert (cut / "cut_0.mcap.unindexed").read_bytes() == original
    with (cut / "cut_0.mcap").open("rb") as f:
        assert make_reader(f).get_summary().statistics.message_count == 12
    bag = Bag(cut)
    assert not bag.unfinished and len(list(bag.records())) == 12


def test_what_is_not_mcap_is_refused(tmp_path):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk_0.mcap").write_bytes(b"not an mcap at all")
    with pytest.raises(BagError, match="not an MCAP file"):
        Bag(tmp_path / "junk")
    with pytest.raises(ValueError, match="not an MCAP file"):
        reindex(tmp_path / "junk")
    with pytest.raises(FileNotFoundError):
        reindex(tmp_path)
