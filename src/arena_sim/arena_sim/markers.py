"""The arena and its insects as visualization_msgs markers (for RViz and Foxglove; no rclpy:
:class:`cyborg_common.markers.Markers`)."""

from __future__ import annotations

import math

from cyborg_common.markers import FIELD_RGBA, FOLLOWER_RGBA, GOAL_RGBA, LEADER_RGBA, Markers

from .arena import Arena
from .engine import ArenaEngine

__all__ = ["MarkerFactory"]

ROCK_RGBA = (0.5, 0.35, 0.2, 1.0)
HILL_RGBA = (0.8, 0.7, 0.4, 0.4)


class MarkerFactory(Markers):
    """Builds the static geometry once and the insects on demand, in ``frame_id``."""

    def static(self, a: Arena):
        """Walls, rocks, hills and the goal region."""
        M, P = self.Marker, self.Point
        out = self.MarkerArray()
        walls = self.marker("walls", 0, M.LINE_STRIP, FIELD_RGBA)
        walls.scale.x = 0.02
        corners = ((0, 0), (a.width, 0), (a.width, a.height), (0, a.height), (0, 0))
        walls.points = [P(x=float(x), y=float(y)) for x, y in corners]
        out.markers.append(walls)
        for k, rock in enumerate(a.rocks):
            m = self.marker("rocks", k, M.LINE_STRIP, ROCK_RGBA)
            m.scale.x = 0.015
            m.points = [P(x=float(x), y=float(y)) for x, y in (*rock, rock[0])]
            out.markers.append(m)
        for k, hill in enumerate(a.hills):
            m = self.marker("hills", k, M.CYLINDER, HILL_RGBA)
            m.pose.position.x, m.pose.position.y = hill.center
            m.scale.x = m.scale.y = 4 * hill.sigma
            m.scale.z = hill.height
            out.markers.append(m)
        goal = self.marker("goal", 0, M.CYLINDER, GOAL_RGBA)
        goal.pose.position.x, goal.pose.position.y = a.goal_center
        goal.scale.x = goal.scale.y = 2 * a.goal_radius
        goal.scale.z = 0.005
        out.markers.append(goal)
        return out

    def insects(self, static, engine: ArenaEngine):
        """The static markers plus one box per insect at its true pose (leader in yellow)."""
        out = self.MarkerArray(markers=list(static.markers))
        for i in range(engine.n):
            rgba = LEADER_RGBA if i == engine.leader_id else FOLLOWER_RGBA
            m = self.marker("insects", i, self.Marker.CUBE, rgba)
            m.pose.position.x, m.pose.position.y = float(engine.pos[i, 0]), float(engine.pos[i, 1])
            yaw = float(engine.heading[i])
            m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            m.scale.x, m.scale.y, m.scale.z = (
                float(engine.ind.length[i]),
                engine.model.body_width,
                0.02,
            )
            out.markers.append(m)
        return out
