"""Message types for rosbags: ROS 2 Jazzy's standard ones plus cyborg_msgs from its .msg files."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore


def cyborg_msg_dir() -> Path:
    """The installed share/cyborg_msgs/msg (or the source tree's, outside a built workspace)."""
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("cyborg_msgs")) / "msg"
    except (ImportError, LookupError, ValueError):
        return Path(__file__).resolve().parents[2] / "cyborg_msgs" / "msg"


@lru_cache
def typestore() -> Typestore:
    """A typestore with Jazzy's messages and cyborg_msgs' definitions."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types = {}
    for path in sorted(cyborg_msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"cyborg_msgs/msg/{path.stem}"))
    store.register(types)
    return store
