"""Read a bag, whoever wrote it: a rosbag2 directory (MCAP or SQLite storage, metadata versions
4 to 9) or a single ``.mcap`` file without ``metadata.yaml``. A recording cut short (a lone
``.mcap`` without its summary, a directory of MCAP files without ``metadata.yaml``) is read up to
its last complete record (:mod:`swarm_bag.recover`). A bag that cannot be read raises
:class:`BagError` with the reason; a bag with no messages on the requested topics is an error
too, never a silent empty run.

rosbags reads the metadata of every version and the SQLite storage. A directory's MCAP files
are read one by one as raw storage files and their messages chosen by topic name, as rosbag2's
own MCAP plugin does: rosbags' directory reader pairs a file's channels with the metadata's
topics by their offered QoS as well, and silently yields nothing for a topic whose two QoS
records differ.
"""

from __future__ import annotations

import heapq
import sqlite3
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, replace
from functools import cached_property
from pathlib import Path, PurePath

import yaml
from mcap.exceptions import McapError
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.interfaces import Qos
from rosbags.rosbag2 import Reader, ReaderError
from rosbags.rosbag2.metadata import parse_qos

from cyborg_common.cli import EXIT_BAD_INPUT, ErrorKinds

from . import recover
from .types import typestore


class BagError(RuntimeError):
    """A bag that cannot be read, or lacks what was asked of it."""


BAG_ERRORS: ErrorKinds = ((BagError, EXIT_BAD_INPUT),)
"""What a bag error means to a shell (:mod:`cyborg_common.cli`)."""


@dataclass(frozen=True)
class Topic:
    """One topic of a bag: its type, message count and offered QoS."""

    name: str
    msgtype: str  # e.g. cyborg_msgs/msg/SwarmState
    count: int
    offered_qos: tuple[Qos, ...] = ()  # the recorded publishers' QoS, if the bag has it


@dataclass(frozen=True)
class Record:
    """One message as stored: topic, time and raw CDR."""

    topic: str
    msgtype: str
    timestamp: int  # ns, receive time as recorded
    data: bytes  # CDR


class Bag:
    """A rosbag2 directory or a lone .mcap, read without rosbag2."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f"no bag at {self.path}")
        self.is_lone_mcap = self.path.is_file() and self.path.suffix == ".mcap"
        # files read by scanning, up to their last complete record: a recording cut short
        self.unfinished: list[Path] = []
        if self.is_lone_mcap and not recover.has_summary(self.path):
            self.unfinished = [self.path]
        elif not self.is_lone_mcap and not (self.path / "metadata.yaml").exists():
            self.unfinished = recover.storage_files(self.path) if self.path.is_dir() else []
            if not self.unfinished:
                raise BagError(
                    f"{self.path} is neither a rosbag2 directory (no metadata.yaml) nor a .mcap "
                    "file"
                )
        # duration: s between the first and last message
        self.topics, self.duration = self._scanned() if self.unfinished else self._summary()
        self.custom_data = self._custom_data()
        self.sqlite_files: list[Path] = []
        if self.unfinished:
            self.mcap_files = self.unfinished
        elif self.is_lone_mcap:
            self.mcap_files = [self.path]
        else:
            self.mcap_files = self._storage_files("mcap")
            self.sqlite_files = self._storage_files("sqlite3")

    @cached_property
    def _metadata(self) -> dict:
        """The directory's ``rosbag2_bagfile_information``, read once ({} without the file)."""
        path = self.path / "metadata.yaml"
        if self.is_lone_mcap or not path.exists():
            return {}
        try:
            return yaml.safe_load(path.read_text())["rosbag2_bagfile_information"]
        except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
            raise BagError(f"cannot read {path}: {exc}") from None

    def _custom_data(self) -> dict[str, str]:
        """What run this is, as its recorder wrote it in ``metadata.yaml`` (empty without)."""
        data = self._metadata.get("custom_data") or {}
        return {str(k): str(v) for k, v in data.items()} if isinstance(data, dict) else {}

    def _scanned(self) -> tuple[dict[str, Topic], float]:
        """The topics and duration of the unfinished files, read up to their last complete
        record."""
        counts: Counter[str] = Counter()
        types: dict[str, Topic] = {}
        times: list[int] = []
        for path in self.unfinished:
            scanned = recover.scan(path)
            if not scanned.is_mcap:
                raise BagError(f"{path} is not an MCAP file ({scanned.stopped_by})")
            for cid, c in scanned.channels.items():
                schema = scanned.schemas.get(c.schema_id)
                qos = tuple(parse_qos(c.metadata.get("offered_qos_profiles", "")))
                types.setdefault(c.topic, Topic(c.topic, schema.name if schema else "", 0, qos))
                counts[c.topic] += scanned.counts[cid]
            times += [t for t in (scanned.start_ns, scanned.end_ns) if t is not None]
        topics = {name: replace(t, count=counts[name]) for name, t in types.items()}
        return topics, (max(times) - min(times)) * 1e-9 if times else 0.0

    def _storage_files(self, storage: str) -> list[Path]:
        """The directory's storage files in order if its storage is ``storage`` (mcap or
        sqlite3) and not compressed by rosbag2, per file or per message ([] otherwise: rosbags'
        reader then reads and decompresses it)."""
        info = self._metadata
        compressed = str(info.get("compression_mode", "") or "").lower() in ("file", "message")
        if info.get("storage_identifier") != storage or compressed:
            return []
        return [self.path / PurePath(p).name for p in info["relative_file_paths"]]

    def _summary(self) -> tuple[dict[str, Topic], float]:
        """The topics and the duration (s), from the MCAP summary or the bag's metadata, in one
        read."""
        try:
            if self.is_lone_mcap:
                with self.path.open("rb") as f:
                    summary = make_reader(f).get_summary()
                if summary is None:  # recovery writes one; a file without is not a bag's yet
                    raise BagError(f"{self.path} has no MCAP summary: run swarm_bag reindex")
                stats = summary.statistics
                counts = dict(stats.channel_message_counts) if stats else {}
                topics = {
                    c.topic: Topic(
                        c.topic,
                        summary.schemas[c.schema_id].name,
                        counts.get(cid, 0),
                        tuple(parse_qos(c.metadata.get("offered_qos_profiles", ""))),
                    )
                    for cid, c in summary.channels.items()
                }
                duration = (
                    (stats.message_end_time - stats.message_start_time) * 1e-9
                    if stats and stats.message_count
                    else 0.0
                )
                return topics, duration
            # rosbags' plain Reader: the metadata and storage only, so a type it cannot parse (a
            # service event's definition) does not refuse the whole bag
            with Reader(self.path) as reader:
                topics = {
                    c.topic: Topic(
                        c.topic,
                        c.msgtype,
                        c.msgcount,
                        tuple(getattr(c.ext, "offered_qos_profiles", ())),
                    )
                    for c in reader.connections
                }
                return topics, reader.duration * 1e-9 if reader.message_count else 0.0
        except (AnyReaderError, ReaderError, McapError, OSError, KeyError, ValueError) as exc:
            raise BagError(f"cannot read {self.path}: {exc}") from None

    def records(self, topics: list[str] | None = None) -> Iterator[Record]:
        """Messages in time order, optionally only ``topics``. A damaged file is a BagError, also
        when the storage reader would skip what it cannot index: the messages read per topic are
        checked against the counts the bag lists.
        """
        wanted = set(topics) if topics else None
        read: Counter[str] = Counter()
        try:
            if self.unfinished:
                stream = heapq.merge(
                    *(_scanned_records(p, wanted) for p in self.unfinished),
                    key=lambda r: r.timestamp,
                )
            elif self.mcap_files:
                stream = heapq.merge(
                    *(_records(Reader(p), wanted) for p in self.mcap_files),
                    key=lambda r: r.timestamp,
                )
            elif self.sqlite_files:
                stream = heapq.merge(
                    *(_sqlite_records(p, wanted) for p in self.sqlite_files),
                    key=lambda r: r.timestamp,
                )
            else:
                stream = _records(Reader(self.path), wanted)
            for record in stream:
                read[record.topic] += 1
                yield record
        except (AnyReaderError, ReaderError, OSError) as exc:
            raise BagError(f"cannot read {self.path}: {exc}") from None
        except (
            Exception
        ) as exc:  # a decompressor's or parser's own error (zstd, lz4, struct) on damaged bytes
            raise BagError(f"{self.path} is damaged: {type(exc).__name__}: {exc}") from None
        short = [
            f"{read[t.name]} of {t.count} on {t.name}"
            for t in self.topics.values()
            if (wanted is None or t.name in wanted) and read[t.name] < t.count
        ]
        if short:
            raise BagError(f"{self.path} is damaged: read only {', '.join(short)}")

    def deserialize(self, record: Record):
        """The message a record holds, decoded with its type's definition."""
        return typestore().deserialize_cdr(record.data, record.msgtype)

    def require(self, topics: list[str]) -> None:
        """BagError unless every topic is in the bag with at least one message."""
        missing = [t for t in topics if self.topics.get(t) is None or self.topics[t].count == 0]
        if missing:
            raise BagError(f"{self.path} has no messages on {', '.join(missing)}")


def _sqlite_records(path: Path, wanted: set[str] | None) -> Iterator[Record]:
    """The messages of a rosbag2 SQLite3 storage file on the ``wanted`` topics (all if None), in
    time order, chosen by topic name (as for MCAP: rosbags' directory reader also matches QoS)."""
    # immutable: a finished bag is only read (no -shm/-wal files written beside it)
    con = sqlite3.connect(f"file:{path}?mode=ro&immutable=1", uri=True)
    try:
        topics = {
            tid: (name, msgtype)
            for tid, name, msgtype in con.execute("SELECT id, name, type FROM topics")
        }
        rows = con.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp")
        for tid, timestamp, data in rows:
            name, msgtype = topics[tid]
            if wanted is None or name in wanted:
                yield Record(name, msgtype, timestamp, bytes(data))
    except (sqlite3.Error, KeyError) as exc:
        raise ReaderError(f"{path}: {exc}") from exc
    finally:
        con.close()


def _scanned_records(path: Path, wanted: set[str] | None) -> Iterator[Record]:
    """The messages of an unfinished MCAP file on the ``wanted`` topics (all if None), read up
    to its last complete record."""
    for channel, schema, m in recover.messages(path):
        if wanted is None or channel.topic in wanted:
            yield Record(channel.topic, schema.name if schema else "", m.log_time, bytes(m.data))


def _records(reader: AnyReader | Reader, wanted: set[str] | None) -> Iterator[Record]:
    """The reader's messages on the ``wanted`` topics (all if None), opened and closed here."""
    with reader:
        connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
        if connections:  # (rosbags reads an empty list as every connection)
            for c, timestamp, data in reader.messages(connections=connections):
                yield Record(c.topic, c.msgtype, timestamp, bytes(data))
