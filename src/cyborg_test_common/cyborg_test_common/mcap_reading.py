"""Reading what a recorder left of an MCAP file, as an independent reader (Foxglove's mcap)."""

from __future__ import annotations

import struct
from pathlib import Path

from mcap.exceptions import EndOfFile
from mcap.records import Message
from mcap.stream_reader import StreamReader


def complete_messages(path: Path) -> int:
    """Messages in the complete records of a possibly unfinished MCAP (Foxglove's stream reader)."""
    count = 0
    with path.open("rb") as f:
        try:
            for record in StreamReader(f, emit_chunks=False).records:
                count += isinstance(record, Message)
        except (EndOfFile, struct.error):
            pass  # the unfinished tail (cut inside a record's length field: struct.error)
    return count
