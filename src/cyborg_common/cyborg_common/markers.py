"""What every drawing of the swarm for RViz and Foxglove shares (no rclpy): one way to make a
marker, and the colours that say the same thing in every drawing (arena_sim's truth, the live
view's estimate).

Duck-typed on the message classes the caller passes (``Marker``, ``MarkerArray``, ``Point``);
the nodes pass visualization_msgs' and geometry_msgs'.
"""

from __future__ import annotations

__all__ = ["FIELD_RGBA", "FOLLOWER_RGBA", "GOAL_RGBA", "LEADER_RGBA", "Markers"]

FIELD_RGBA = (0.4, 0.4, 0.4, 1.0)  # the field's edge (walls)
GOAL_RGBA = (0.1, 0.8, 0.1, 0.3)
LEADER_RGBA = (0.9, 0.7, 0.1, 1.0)
FOLLOWER_RGBA = (0.2, 0.4, 0.9, 1.0)


class Markers:
    """Makes markers of the given message classes in ``frame_id`` (the arena frame)."""

    def __init__(self, marker_cls, array_cls, point_cls, frame_id: str):
        self.Marker, self.MarkerArray, self.Point = marker_cls, array_cls, point_cls
        self.frame_id = frame_id

    def marker(self, ns: str, mid: int, kind: int, rgba: tuple[float, float, float, float]):
        """One ADD marker with identity orientation, colour ``rgba``."""
        m = self.Marker(ns=ns, id=mid, type=kind, action=self.Marker.ADD)
        m.header.frame_id = self.frame_id
        m.pose.orientation.w = 1.0
        m.color.r, m.color.g, m.color.b, m.color.a = rgba
        return m
