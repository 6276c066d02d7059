"""Bags cut short: a recorder killed with SIGKILL, or power lost, mid-recording.

Such a bag has an MCAP file without its summary (the index and statistics written at close) and,
when no file was finished, no ``metadata.yaml``. :func:`scan` reads an MCAP file record by record
from its start and stops at the first incomplete or damaged record, so everything before it (every
chunk the recorder flushed) is kept. :func:`reindex` makes the directory a complete rosbag2 bag
again, as ``ros2 bag reindex`` does: each unfinished file is rewritten whole with its summary (the
original is kept beside it as ``NAME.mcap.unindexed``) and ``metadata.yaml`` is written from the
files' contents. Pure: the mcap library and PyYAML, no rclpy.
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Header, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import Writer

from .writer import ros_distro

__all__ = ["McapScan", "has_summary", "messages", "reindex", "scan", "storage_files"]

UNINDEXED_SUFFIX = ".unindexed"  # the original of a file reindex rewrote
_INDEX = re.compile(r"_(\d+)\.mcap$")


@dataclass
class McapScan:
    """What an MCAP file holds up to its last complete record."""

    path: Path
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    counts: Counter[int] = field(default_factory=Counter)  # messages per channel id
    start_ns: int | None = None  # log time of the first message
    end_ns: int | None = None  # log time of the last message
    is_mcap: bool = False  # the file starts with an MCAP header
    complete: bool = False  # the file ends with its footer: it was closed
    stopped_by: str = ""  # why the scan stopped early (an incomplete or damaged record)

    @property
    def message_count(self) -> int:
        """Messages read."""
        return sum(self.counts.values())


def _stream(path: Path, into: McapScan) -> Iterator[Message]:
    """The file's messages in file order, filling ``into`` as it goes; stops quietly at the first
    record that cannot be read whole."""
    with path.open("rb") as f:
        reader = StreamReader(f, validate_crcs=True)
        try:
            for record in reader.records:
                if isinstance(record, Header):
                    into.is_mcap = True
                elif isinstance(record, Schema):
                    into.schemas[record.id] = record
                elif isinstance(record, Channel):
                    into.channels[record.id] = record
                elif isinstance(record, Message):
                    into.counts[record.channel_id] += 1
                    t = record.log_time
                    into.start_ns = t if into.start_ns is None else min(into.start_ns, t)
                    into.end_ns = t if into.end_ns is None else max(into.end_ns, t)
                    yield record
            into.complete = True
        except Exception as exc:
            # a truncated or damaged record: the mcap library's EndOfFile or CRC error, a short
            # read, or a decompressor's own error on a chunk cut short (zstd, lz4)
            into.stopped_by = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def scan(path: str | Path) -> McapScan:
    """Read ``path`` up to its last complete record (schemas, channels, message counts, times)."""
    result = McapScan(Path(path))
    for _ in _stream(result.path, result):
        pass
    return result


def messages(path: str | Path) -> Iterator[tuple[Channel, Schema | None, Message]]:
    """The messages of ``path`` up to its last complete record, with their channels and schemas,
    in file order."""
    result = McapScan(Path(path))
    for message in _stream(result.path, result):
        channel = result.channels[message.channel_id]
        yield channel, result.schemas.get(channel.schema_id), message


def has_summary(path: Path) -> bool:
    """Whether the file was closed properly (its summary is readable)."""
    try:
        with path.open("rb") as f:
            return make_reader(f).get_summary() is not None
    except Exception:  # an unfinished file: the reader misreads its tail (any error)
        return False


def storage_files(directory: Path) -> list[Path]:
    """A bag directory's MCAP files in recording order (``NAME_0.mcap``, ``NAME_1.mcap``, ...)."""

    def index(p: Path) -> tuple[int, str]:
        m = _INDEX.search(p.name)
        return (int(m.group(1)) if m else -1, p.name)

    return sorted(directory.glob("*.mcap"), key=index)


def _rewrite(path: Path, scanned: McapScan) -> None:
    """Write ``path`` again, whole and indexed, from what its scan could read; keep the original."""
    tmp = path.with_suffix(".mcap.tmp")
    with tmp.open("wb") as f:
        writer = Writer(f)
        writer.start(profile="ros2", library="swarm_bag reindex")
        schema_ids = {
            sid: writer.register_schema(s.name, s.encoding, s.data)
            for sid, s in scanned.schemas.items()
        }
        channel_ids = {
            cid: writer.register_channel(
                c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0), c.metadata
            )
            for cid, c in scanned.channels.items()
        }
        for channel, _, m in messages(path):
            writer.add_message(
                channel_ids[channel.id], m.log_time, m.data, m.publish_time, m.sequence
            )
        writer.finish()
    path.rename(path.with_name(path.name + UNINDEXED_SUFFIX))
    tmp.rename(path)


def reindex(directory: str | Path, typestore=None) -> Path:
    """Make ``directory`` a complete rosbag2 bag: unfinished MCAP files rewritten with their
    summaries, ``metadata.yaml`` written from the files; returns the metadata's path.

    ``typestore`` (rosbags) gives each topic's type description hash where it knows the type.
    Raises FileNotFoundError when the directory holds no MCAP file, ValueError for a file that is
    not MCAP.
    """
    directory = Path(directory)
    files = storage_files(directory)
    if not files:
        raise FileNotFoundError(f"no .mcap file in {directory}")
    entries: list[dict[str, Any]] = []
    topics: dict[str, dict[str, Any]] = {}
    counts: Counter[str] = Counter()
    for path in files:
        scanned = scan(path)
        if not scanned.is_mcap:
            raise ValueError(f"{path} is not an MCAP file ({scanned.stopped_by})")
        if not scanned.complete or not has_summary(path):
            _rewrite(path, scanned)
        entries.append(
            {
                "path": path.name,
                "starting_time": {"nanoseconds_since_epoch": scanned.start_ns or 0},
                "duration": {"nanoseconds": (scanned.end_ns or 0) - (scanned.start_ns or 0)},
                "message_count": scanned.message_count,
            }
        )
        for cid, c in scanned.channels.items():
            schema = scanned.schemas.get(c.schema_id)
            msgtype = schema.name if schema else ""
            topics.setdefault(c.topic, _topic_metadata(c, msgtype, typestore))
            counts[c.topic] += scanned.counts[cid]
    timed = [e for e in entries if e["message_count"]]
    starts = [e["starting_time"]["nanoseconds_since_epoch"] for e in timed]
    start = min(starts, default=0)
    end = max(
        (s + e["duration"]["nanoseconds"] for s, e in zip(starts, timed, strict=True)), default=0
    )
    info = {
        "version": 9,
        "storage_identifier": "mcap",
        "relative_file_paths": [e["path"] for e in entries],
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": sum(e["message_count"] for e in entries),
        "topics_with_message_count": [
            {"topic_metadata": meta, "message_count": counts[name]} for name, meta in topics.items()
        ],
        "compression_format": "",
        "compression_mode": "",
        "files": entries,
        "custom_data": {"reindexed_by": "swarm_bag reindex"},
        "ros_distro": ros_distro(),
    }
    out = directory / "metadata.yaml"
    tmp = directory / "metadata.yaml.tmp"
    tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
    tmp.replace(out)
    return out


def _topic_metadata(channel: Channel, msgtype: str, typestore) -> dict:
    qos = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "") or "[]") or []
    digest = ""
    if typestore is not None and msgtype in typestore.types:
        digest = typestore.hash_rihs01(msgtype)
    return {
        "name": channel.topic,
        "offered_qos_profiles": qos,
        "serialization_format": channel.message_encoding,
        "type": msgtype,
        "type_description_hash": digest,
    }
