"""Generated ROS message classes by type name, as topics and bags name them."""

from __future__ import annotations

import importlib


def message_class(type_name: str) -> type:
    """'geometry_msgs/msg/PoseStamped' -> the generated class (ImportError or AttributeError if that
    interface package is not installed here, ValueError for a malformed name).
    """
    pkg, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
