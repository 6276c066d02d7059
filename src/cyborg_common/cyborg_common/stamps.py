"""Time stamps: float seconds to and from the (sec, nanosec) of builtin_interfaces/Time (pure)."""

from __future__ import annotations

import math


def to_parts(t: float) -> tuple[int, int]:
    """(sec, nanosec) of ``t`` s; nanosec stays below 1e9 whatever the rounding."""
    sec = math.floor(t)
    return int(sec), min(round((t - sec) * 1e9), 999_999_999)


def seconds(stamp) -> float:
    """S of anything with ``sec`` and ``nanosec`` (an rclpy or a rosbags Time)."""
    return stamp.sec + stamp.nanosec * 1e-9


def wire_time(t: float) -> float:
    """``t`` s as a builtin_interfaces/Time carries it (whole nanoseconds)."""
    sec, nanosec = to_parts(t)
    return sec + nanosec * 1e-9
